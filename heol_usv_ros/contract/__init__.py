"""The boundary every node meets: topics, message <-> core conversions, fleet, parameters.

ROS-free: conversions work on rclpy and rosbags messages alike (duck-typed fields).
"""
