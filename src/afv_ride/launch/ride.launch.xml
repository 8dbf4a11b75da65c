<?xml version="1.0"?>
<!--
  The ride graph as separate processes on a real ROS 2 Jazzy install:
    ros2 launch afv_ride ride.launch.xml [bag_path:=bags/runs/NAME] [mode:=realtime|fast]
  terrain, dynamics and recorder with their packaged parameter files. The terrain holds its
  stream until both the dynamics node and the recorder subscribe (min_subscribers 2), streams
  one run and exits; Ctrl-C closes the bag. DDS stays on the loopback: every node applies the
  project's Fast DDS loopback profile unless FASTRTPS_DEFAULT_PROFILES_FILE is set (README).
  Checked by src/afv_ride/test/test_launch_file.py (launch itself is not installable there).

  Node names are those of afv_interfaces.names (terrain, dynamics, recorder); topic and
  service names are relative and the parameter files use the `/**` key, so the whole graph
  runs under a namespace when included from a launch file of your own:
    <group>
      <push_ros_namespace namespace="vehicle_2"/>
      <include file="$(find-pkg-share afv_ride)/launch/ride.launch.xml"/>
    </group>
  (topics /vehicle_2/terrain/wheel_inputs, ...; /clock and /diagnostics stay global).
-->
<launch>
  <arg name="bag_path" default="" description="bag directory to write (must not exist); empty: a fresh bags/runs/ride_&lt;UTC time&gt;[_&lt;namespace&gt;]"/>
  <arg name="mode" default="realtime" description="terrain pacing: realtime or fast (owns /clock)"/>

  <node pkg="afv_ride" exec="recorder_node" name="recorder" output="screen">
    <param from="$(find-pkg-share afv_ride)/config/recorder.yaml"/>
    <param name="bag_path" value="$(var bag_path)"/>
  </node>

  <node pkg="afv_dynamics" exec="dynamics_node" name="dynamics" output="screen">
    <param from="$(find-pkg-share afv_dynamics)/config/dynamics.yaml"/>
  </node>

  <node pkg="afv_terrain" exec="terrain_node" name="terrain" output="screen">
    <param from="$(find-pkg-share afv_terrain)/config/terrain.yaml"/>
    <param name="mode" value="$(var mode)"/>
    <param name="min_subscribers" value="2"/>
    <param name="exit_when_done" value="true"/>
  </node>
</launch>
