"""Seat-accelerometer recordings: import, conditioning (no rclpy)."""
