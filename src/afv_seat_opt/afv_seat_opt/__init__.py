"""Crew-seat suspension optimisation (core: plain numpy/scipy, no rclpy)."""
