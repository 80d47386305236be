"""Plausibility bounds on inputs: what the core refuses before it computes a command.

Bounds are generous (no USV exceeds them) so that only broken data trips them: NaN, Inf,
1e300, a position beyond any UTM coordinate.
"""

from __future__ import annotations

import math

MAX_POSITION_M = 1.0e8  # beyond any projected coordinate on Earth
MAX_SPEED_M_S = 100.0
MAX_YAW_RATE_RAD_S = 50.0
MAX_HEADING_RAD = 1.0e6  # an unwrapped heading: some 160 000 turns
MAX_ACCELERATION_M_S2 = 1.0e3
MAX_TIME_S = 1.0e11  # seconds since the epoch, with a wide margin


def _bad(value: float, bound: float) -> bool:
    return not (math.isfinite(value) and abs(value) <= bound)


def state_problem(t: float, x: float, y: float, psi: float, u: float, v: float,
                  r: float = 0.0) -> str | None:
    """Why a state sample is unusable, or None."""
    # abs(NaN) <= b and abs(±inf) <= b are False: one chain tells a good sample at once.
    if (abs(t) <= MAX_TIME_S and abs(x) <= MAX_POSITION_M and abs(y) <= MAX_POSITION_M
            and abs(psi) <= MAX_HEADING_RAD and abs(u) <= MAX_SPEED_M_S
            and abs(v) <= MAX_SPEED_M_S and abs(r) <= MAX_YAW_RATE_RAD_S):
        return None
    if _bad(t, MAX_TIME_S):
        return f"time {t!r} s"
    if _bad(x, MAX_POSITION_M) or _bad(y, MAX_POSITION_M):
        return f"position ({x!r}, {y!r}) m"
    if _bad(psi, MAX_HEADING_RAD):
        return f"heading {psi!r} rad"
    if _bad(u, MAX_SPEED_M_S) or _bad(v, MAX_SPEED_M_S):
        return f"velocity ({u!r}, {v!r}) m/s"
    if _bad(r, MAX_YAW_RATE_RAD_S):
        return f"yaw rate {r!r} rad/s"
    return None


def reference_problem(p: complex, v: complex, a: complex) -> str | None:
    """Why a reference sample is unusable, or None."""
    if (abs(p.real) <= MAX_POSITION_M and abs(p.imag) <= MAX_POSITION_M
            and abs(v.real) <= MAX_SPEED_M_S and abs(v.imag) <= MAX_SPEED_M_S
            and abs(a.real) <= MAX_ACCELERATION_M_S2 and abs(a.imag) <= MAX_ACCELERATION_M_S2):
        return None
    if _bad(p.real, MAX_POSITION_M) or _bad(p.imag, MAX_POSITION_M):
        return f"reference position {p!r} m"
    if _bad(v.real, MAX_SPEED_M_S) or _bad(v.imag, MAX_SPEED_M_S):
        return f"reference velocity {v!r} m/s"
    if _bad(a.real, MAX_ACCELERATION_M_S2) or _bad(a.imag, MAX_ACCELERATION_M_S2):
        return f"reference acceleration {a!r} m/s²"
    return None
