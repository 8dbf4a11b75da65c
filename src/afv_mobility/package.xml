<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>afv_mobility</name>
  <version>0.1.0</version>
  <description>AFV Ride mobility numerics without a running graph: ride-limiting speeds (NRMM 6 W absorbed power, 2.5 g over obstacles), seat designs for them, campaigns on Dask and mobility maps.</description>
  <maintainer email="afv-ride@example.com">AFV Ride developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>afv_interfaces</exec_depend>
  <exec_depend>afv_dynamics</exec_depend>
  <exec_depend>afv_terrain</exec_depend>
  <exec_depend>afv_seat_opt</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-pyarrow-pip</exec_depend>
  <exec_depend>python3-dask-pip</exec_depend>
  <exec_depend>python3-distributed-pip</exec_depend>
  <exec_depend>python3-threadpoolctl</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
