"""Issue 37: the package uses rclpy through its public API only. Every private name rclpy's
node, lifecycle node, entities and executors carry (their classes' and a live node's
attributes) is looked for in the package's code as an attribute (`x._name`); none may be
found (a subclass defining one would override rclpy's own)."""

from __future__ import annotations

import ast

from conftest import REPO


def _rclpy_private_names() -> set[str]:
    import rclpy
    from rclpy import executors, publisher, service, subscription, timer
    from rclpy.lifecycle import LifecycleNode
    from rclpy.parameter_service import ParameterService

    classes = [LifecycleNode, ParameterService, publisher.Publisher, service.Service,
               subscription.Subscription, timer.Timer, executors.SingleThreadedExecutor,
               executors.MultiThreadedExecutor]
    names = {n for c in classes for k in c.__mro__ for n in vars(k)}
    rclpy.init(args=[])
    try:
        from std_msgs.msg import Empty
        from std_srvs.srv import Trigger

        node = LifecycleNode("private_names")
        entities = [node, node.create_subscription(Empty, "e", print, 1),
                    node.create_publisher(Empty, "e", 1),
                    node.create_service(Trigger, "t", print),
                    node.create_timer(1.0, print), executors.SingleThreadedExecutor()]
        for e in entities:
            names |= set(vars(e))
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return {n for n in names if n.startswith("_") and not n.startswith("__")} | {
        n for n in names if n.startswith("_LifecycleNodeMixin__")}


def _private_uses(source: str, private: set[str]) -> list[str]:
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Attribute) and node.attr in private:
            out.append(f"line {node.lineno}: .{node.attr}")
        elif isinstance(node, ast.FunctionDef) and node.name in private:
            out.append(f"line {node.lineno}: def {node.name}")
    return out


def test_no_private_rclpy_name_is_used(ros_env):
    private = _rclpy_private_names()
    assert {"_service_change_state", "_state_machine", "_set_parameters_callback",
            "_callback_type"} <= private  # what the package used to touch
    found = {}
    for path in sorted([*(REPO / "heol_usv_ros").rglob("*.py"),
                        *(REPO / "sim_node").rglob("*.py")]):
        uses = _private_uses(path.read_text(), private)
        if uses:
            found[str(path.relative_to(REPO))] = uses
    assert found == {}
    assert _private_uses("node._service_change_state.callback = f", private)
