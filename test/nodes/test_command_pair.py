"""Pairing the surge force and the yaw moment of one stamp (allocator, normalised wrench)."""

import time

from heol_usv_ros.nodes.command_pair import CommandPair


def test_a_pair_completes_once_per_stamp_in_either_order():
    pair = CommandPair(0.5)
    assert pair.offer("surge", 10, 1.5) is None  # the yaw moment of stamp 10 is on its way
    assert pair.offer("yaw", 10, -0.2) == (10, 1.5, -0.2)
    assert pair.offer("yaw", 10, -0.2) is None  # a lockstep re-send
    assert pair.offer("yaw", 20, 0.3) is None
    assert pair.offer("surge", 20, 2.0) == (20, 2.0, 0.3)


def test_a_command_far_ahead_of_the_other_stands_alone_with_zero():
    pair = CommandPair(0.5)
    pair.offer("surge", 0, 1.0)
    assert pair.offer("yaw", 0, 0.4) == (0, 1.0, 0.4)
    assert pair.offer("surge", 400_000_000, 1.0) is None  # yaw 0.4 s behind: wait for it
    assert pair.offer("surge", 600_000_000, 1.1) == (600_000_000, 1.1, 0.0)  # 0.6 s: down
    assert pair.offer("yaw", 1_200_000_000, 0.2) == (1_200_000_000, 0.0, 0.2)  # the other way


def test_a_first_command_alone_is_handed_over_after_the_timeout_of_wall_time():
    pair = CommandPair(0.05)
    assert pair.offer("yaw", 5, 0.7) is None
    assert pair.pending_expired() is None
    time.sleep(0.06)
    assert pair.pending_expired() == ("yaw", (5, 0.0, 0.7))
    assert pair.pending_expired() is None  # once
    assert pair.offer("surge", 5, 1.0) is None  # that stamp is done
