<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>afv_data</name>
  <version>0.1.0</version>
  <description>AFV Ride recordings without a running graph: rosbag2 MCAP bags (write, read, recover, re-index), DAQ accelerometer import and conditioning, replay scheduling, signal comparison, end-of-run figures of a ride bag.</description>
  <maintainer email="afv-ride@example.com">AFV Ride developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>afv_interfaces</exec_depend>
  <exec_depend>afv_dynamics</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-pyarrow-pip</exec_depend>
  <exec_depend>python3-ruamel.yaml</exec_depend>
  <exec_depend>python3-zstandard</exec_depend>
  <exec_depend>python3-backports-zstd-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-mcap-ros2-support-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
