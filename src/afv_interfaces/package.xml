<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>afv_interfaces</name>
  <version>0.1.0</version>
  <description>The AFV Ride graph contract: typed settings specs (one source for defaults, units, ranges) and their ROS parameter declarations.</description>
  <maintainer email="afv-ride@example.com">AFV Ride developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
