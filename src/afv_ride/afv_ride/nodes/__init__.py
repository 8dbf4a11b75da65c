"""ROS 2 nodes of afv_ride (recorder, DAQ replay)."""
