"""ROS 2 nodes of afv_seat_opt."""
