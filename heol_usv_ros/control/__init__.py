"""The ROS-free control core: numpy only, no messages, no simulator, no tools."""
