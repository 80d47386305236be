"""HEOL guidance and control of unmanned surface vehicles (ROS-free core and ROS 2 nodes)."""

__version__ = "0.1.0"
