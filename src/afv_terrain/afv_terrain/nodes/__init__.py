"""ROS 2 nodes of afv_terrain."""
