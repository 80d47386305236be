"""HEOL guidance and control of unmanned surface vehicles.

Layers, bottom up (`test/test_architecture.py` holds them):
- `model`: the vessel as both sides of the contract know it (parameters, thrusters, limits);
- `control`: the ROS-free control core (estimators, laws, flatness map, autopilots,
  references, guidance);
- `contract`: the topic table, message <-> core conversions, fleet layout, parameter
  declarations;
- `nodes`: the rclpy nodes and their shared plumbing (the only rclpy code with `sim_node`);
- `tools`: offline tools (cli, simulate, run, compare, replay, bags, plots, docs).
"""
