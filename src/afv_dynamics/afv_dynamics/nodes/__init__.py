"""ROS 2 nodes and message conversions of afv_dynamics."""
