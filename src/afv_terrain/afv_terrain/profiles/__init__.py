"""Road profiles along the ground (plain numpy/scipy, no rclpy)."""
