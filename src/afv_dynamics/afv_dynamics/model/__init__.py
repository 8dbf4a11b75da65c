"""Vehicle-occupant model core (plain numpy/scipy, no rclpy)."""
