"""The surge force and the yaw moment of one stamp, paired (the allocator and the
normalised-wrench adapter act on both at once).

The guidance and the autopilot answer the same odometry sample with the same stamp, on two
topics. A pair is complete when both of a stamp have come; a command more than
`timeout_s` ahead of the other one stands alone with zero for the other axis (that node is
down). A stamp already paired is not paired again (lockstep re-sends).
"""

from __future__ import annotations

import time


class CommandPair:
    def __init__(self, timeout_s: float):
        self.timeout_s = timeout_s
        self.latest: dict[str, tuple[int, float] | None] = {"surge": None, "yaw": None}
        self.done = -1  # stamp of the last pair
        #: (stamp ns, which, value, monotonic time) of a first command whose other one has
        #: never come (its node may not be up): `pending_expired` hands it over.
        self.pending: tuple[int, str, float, float] | None = None

    def offer(self, which: str, ns: int, value: float) -> tuple[int, float, float] | None:
        """Record command `which` ('surge' or 'yaw') of stamp ns [ns]; (ns, τ_u, τ_r) when
        it completes a pair (or stands alone), else None."""
        self.latest[which] = (ns, value)
        if ns <= self.done:
            return None
        other = self.latest["yaw" if which == "surge" else "surge"]
        if other is not None and other[0] == ns:
            other_value = other[1]
        elif other is not None and ns - other[0] > round(self.timeout_s * 1e9):
            other_value = 0.0
        else:
            if other is None:
                self.pending = (ns, which, value, time.monotonic())
            return None
        self.done = ns
        return (ns, value, other_value) if which == "surge" else (ns, other_value, value)

    def pending_expired(self) -> tuple[str, tuple[int, float, float]] | None:
        """(which, (ns, τ_u, τ_r)) of a first command alone for more than `timeout_s` of
        wall time, the other axis zero; None otherwise."""
        p = self.pending
        if p is None or p[0] <= self.done or time.monotonic() - p[3] <= self.timeout_s:
            return None
        ns, which, value = p[:3]
        self.done = ns
        return which, ((ns, value, 0.0) if which == "surge" else (ns, 0.0, value))
