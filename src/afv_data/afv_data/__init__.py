"""AFV Ride recordings without a running graph: rosbag2 MCAP bags (write, read, recover, re-index),
DAQ accelerometer import and conditioning, replay scheduling, signal comparison, end-of-run
figures of a ride bag.
"""
