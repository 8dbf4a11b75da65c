<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>afv_interfaces</name>
  <version>0.1.0</version>
  <description>The AFV Ride graph contract: the topic, service and node names (one table with types, QoS, units, frames, publishers), the QoS profiles, the run/exit helper of every executable, the Fast DDS loopback profile, the stamp and diagnostics helpers, the in-process test helpers, and the typed settings specs (one source for defaults, units, ranges) with their ROS parameter declarations.</description>
  <maintainer email="afv-ride@example.com">AFV Ride developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
