<?xml version="1.0"?>
<!--
  The ride graph as separate processes on a real ROS 2 Jazzy install:
    ros2 launch afv_ride ride.launch.xml [bag_path:=bags/runs/NAME] [mode:=realtime|fast]
                                         [namespace:=/vehicle_2]
  terrain, dynamics and recorder with their packaged parameter files. The terrain holds its
  stream until both the dynamics node and the recorder subscribe (min_subscribers 2; in fast
  mode also until both have announced themselves on the acknowledgement topic, and then it
  stays at most flow_window samples ahead of the slower one). Every node ends with the run
  (exit_when_done): the terrain after its last sample, the dynamics node once it has stepped
  every sample up to the terrain's 'done', the recorder once all of it (and the dynamics
  node's final status) is in the bag, which it closes marked complete; the launch then exits
  0. mode:=fast sets use_sim_time on the dynamics node and the recorder (the terrain owns
  /clock). Ctrl-C closes the bag marked interrupted. DDS stays on the loopback: every node
  applies the project's Fast DDS loopback profile unless FASTRTPS_DEFAULT_PROFILES_FILE is
  set (README). Checked by src/afv_ride/test/test_launch_file.py (launch itself is not
  installable there).

  Node names are those of afv_interfaces.names (terrain, dynamics, recorder); topic and
  service names are relative and the parameter files use the `/**` key, so the whole graph
  runs under a namespace: namespace:=/vehicle_2, or included from a launch file of your own:
    <group>
      <push_ros_namespace namespace="vehicle_2"/>
      <include file="$(find-pkg-share afv_ride)/launch/ride.launch.xml"/>
    </group>
  (topics /vehicle_2/terrain/wheel_inputs, ...; /clock and /diagnostics stay global).
-->
<launch>
  <arg name="bag_path" default="" description="bag directory to write (must not exist); empty: a fresh bags/runs/ride_&lt;UTC time&gt;[_&lt;namespace&gt;]"/>
  <arg name="mode" default="realtime" description="terrain pacing: realtime or fast (owns /clock; the other nodes on sim time)"/>
  <arg name="namespace" default="/" description="namespace of the whole graph, e.g. /vehicle_2"/>
  <!-- Derived: fast mode runs the dynamics node and the recorder on the terrain's /clock. -->
  <let name="use_sim_time" value="$(eval '\'$(var mode)\' == \'fast\'')"/>

  <group>
    <push_ros_namespace namespace="$(var namespace)"/>

    <node pkg="afv_ride" exec="recorder_node" name="recorder" output="screen">
      <param from="$(find-pkg-share afv_ride)/config/recorder.yaml"/>
      <param name="bag_path" value="$(var bag_path)"/>
      <param name="use_sim_time" value="$(var use_sim_time)"/>
      <param name="exit_when_done" value="true"/>
      <!-- The graph's topics (relative: in the namespace), so that the recorder announces
           itself to the terrain only once it records every one of them. -->
      <param name="topics" value="[terrain/wheel_inputs, terrain/status, dynamics/seat/imu, dynamics/head/imu, dynamics/body_accelerations, dynamics/state, dynamics/comfort, /diagnostics, /clock]"/>
    </node>

    <node pkg="afv_dynamics" exec="dynamics_node" name="dynamics" output="screen">
      <param from="$(find-pkg-share afv_dynamics)/config/dynamics.yaml"/>
      <param name="use_sim_time" value="$(var use_sim_time)"/>
      <param name="exit_when_done" value="true"/>
    </node>

    <node pkg="afv_terrain" exec="terrain_node" name="terrain" output="screen">
      <param from="$(find-pkg-share afv_terrain)/config/terrain.yaml"/>
      <param name="mode" value="$(var mode)"/>
      <param name="min_subscribers" value="2"/>
      <param name="exit_when_done" value="true"/>
    </node>
  </group>
</launch>
