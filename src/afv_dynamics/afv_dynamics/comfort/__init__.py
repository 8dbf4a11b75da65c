"""ISO 2631-1 frequency weighting and comfort metrics (plain numpy/scipy, no rclpy)."""
