<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>afv_ride</name>
  <version>0.1.0</version>
  <description>Bring-up of the AFV Ride graph: the afv-ride command-line tool, the composed graph, its nodes (recorder, DAQ replay, live view) and the Foxglove live view; the numerics it drives live in afv_data and afv_mobility.</description>
  <maintainer email="afv-ride@example.com">AFV Ride developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>afv_interfaces</exec_depend>
  <exec_depend>afv_dynamics</exec_depend>
  <exec_depend>afv_terrain</exec_depend>
  <exec_depend>afv_seat_opt</exec_depend>
  <exec_depend>afv_data</exec_depend>
  <exec_depend>afv_mobility</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <exec_depend>python3-websockets</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
