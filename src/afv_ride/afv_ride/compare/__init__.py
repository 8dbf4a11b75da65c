"""Comparison of two acceleration signals (no rclpy)."""
