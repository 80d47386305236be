"""The vessel_status node (issue 38): it reads the /diagnostics of its namespace's nodes only
(not another vessel's, not its own) and reports the vessel's one status. In process."""

from __future__ import annotations

from test_frozen_stamps import rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN


def _array(*statuses: tuple[str, bytes, str]):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    msg = DiagnosticArray()
    msg.status = [DiagnosticStatus(name=n, level=lv, message=m) for n, lv, m in statuses]
    return msg


def test_the_vessels_status_from_its_own_nodes_only(rclpy_args):  # noqa: F811
    import rclpy

    from heol_usv_ros.nodes.vessel_status import VesselStatusNode

    rclpy.try_shutdown()
    rclpy.init(args=["--ros-args", "-r", "__ns:=/usv1"])
    node = VesselStatusNode()
    try:
        assert node._status()[0] == WARN  # nothing heard yet
        node._on_diagnostics(_array(("/usv1/guidance", OK, "commanding"),
                                    ("/usv1/autopilot", OK, "commanding"),
                                    ("/usv2/guidance", ERROR, "stale odometry"),
                                    ("/usv1/vessel_status", ERROR, "its own"),
                                    ("/usv1/sub/thing", ERROR, "not a node of usv1")))
        assert node._status() == (OK, "all 2 nodes OK", {"autopilot": "OK",
                                                          "guidance": "OK"})
        node._on_diagnostics(_array(("/usv1/allocator", WARN, "manual: the operator drives")))
        level, message, _ = node._status()
        assert level == WARN and message == "allocator WARN: manual: the operator drives"
    finally:
        node.destroy_node()


def test_a_level_reads_the_same_from_rclpy_bytes_and_a_bags_int():
    from diagnostic_msgs.msg import DiagnosticStatus

    from heol_usv_ros.nodes.diagnostics import level_name, level_number

    for level, n, name in ((DiagnosticStatus.OK, 0, "OK"), (DiagnosticStatus.WARN, 1, "WARN"),
                           (DiagnosticStatus.ERROR, 2, "ERROR")):
        assert level_number(level) == level_number(n) == n
        assert level_name(level) == level_name(n) == name
    assert level_number(DiagnosticStatus.STALE) == 3
