"""The guidance reads its reference's CDR with numpy (contract.cdr.trajectory_arrays): the
same reference as rclpy's message gives, without holding the control steps (a mission of
4000 points took 80-230 ms through rclpy's objects); bytes it cannot read are refused in
one line, the reference held is kept. In-process: callbacks fed directly."""

from __future__ import annotations

from published import captured_guidance
from rclpy.serialization import serialize_message
from test_frozen_stamps import _reference, rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.control.reference import SampledReference


def test_the_reference_from_its_bytes_is_the_one_from_the_message(rclpy_args):  # noqa: F811
    rclpy_args("use_sim_time:=false")
    with captured_guidance(listened=False) as node:
        msg = _reference()
        node._on_reference(serialize_message(msg))
        want = SampledReference.from_msg(msg)
        got = node.reference
        assert got is not None and got.times == want.times
        assert got.p == want.p and got.v == want.v and got.a == want.a
        for t in (want.times[0] + 0.05, want.times[3] + 0.01, want.times[-1] - 0.07):
            assert got.sample(t) == want.sample(t)
        node._on_reference(b"\x00\x01\x00\x00" + b"\x07" * 40)  # not a trajectory
        assert node.reference is got  # the reference held is kept
        assert "does not deserialize" in node.health.refused_reason
