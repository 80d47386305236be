"""The rclpy nodes (thin: messages in, core calls, messages out) and their plumbing."""
