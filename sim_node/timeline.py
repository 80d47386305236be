"""The plant's clock of events: odometry samples, their arrivals, and the integration between.

Shared by the offline loop and the simulator node (lockstep and realtime), so that every
one of them takes the same samples at the same times and applies each command from the
same instant. Sample k is taken at s_k = k·T (+ stamp jitter) and arrives at a_k ≥ s_k
(+ latency, in order). At one time a sample comes before an arrival, so with no latency
the command computed from a sample acts from its own stamp (the loop of SPEC §4).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterator

import numpy as np

from .environment import OdometryTiming

SAMPLE, ARRIVAL = 0, 1


#: An event: (t [s] simulated time, SAMPLE or ARRIVAL, sample index k, stamp of k [s]).
Event = tuple[float, int, int, float]


def _times(timing: OdometryTiming, period_s: float) -> Iterator[tuple[float, float]]:
    """(s_k, a_k) [s] for k = 0, 1, ...: sample times and arrival times, seeded."""
    if timing.stamp_jitter_s > 0.5 * period_s:
        raise ValueError(f"stamp_jitter_s {timing.stamp_jitter_s} s must be at most half the "
                         f"period ({period_s} s): samples would change order")
    rng = np.random.default_rng(timing.seed)
    jitter, lat, lat_j = timing.stamp_jitter_s, timing.latency_s, timing.latency_jitter_s
    last_arrival = -math.inf
    k = 0
    while True:
        s = k * period_s
        if jitter > 0.0 and k > 0:
            s += jitter * (2.0 * rng.random() - 1.0)
        a = s + lat
        if lat_j > 0.0:
            a += lat_j * rng.random()
        a = last_arrival = max(a, last_arrival)
        yield s, a
        k += 1


def events(timing: OdometryTiming, period_s: float,
           duration_s: float | None) -> Iterator[Event]:
    """Every sample and arrival up to duration_s (samples 0..round(duration/T); None: for
    ever), in time order; at equal times the sample first. Arrivals keep the sample
    order, so this is a merge of two sorted sequences."""
    count = None if duration_s is None else int(round(duration_s / period_s)) + 1
    end = math.inf if duration_s is None else duration_s + 1e-9
    pending: deque[tuple[float, int, float]] = deque()  # (a_k, k, s_k) not yet arrived
    for k, (s, a) in enumerate(_times(timing, period_s)):
        if count is not None and k >= count:
            break
        while pending and pending[0][0] < s:
            a_j, j, s_j = pending.popleft()
            yield a_j, ARRIVAL, j, s_j
        yield s, SAMPLE, k, s
        pending.append((a, k, s))
    for a_j, j, s_j in pending:
        if a_j > end:  # what arrives after the end is never used
            return
        yield a_j, ARRIVAL, j, s_j


def substeps(t0: float, t1: float, max_step_s: float) -> tuple[int, float]:
    """(n, h): n equal RK4 steps of h <= max_step_s from t0 to t1 (n = 0 if t1 <= t0)."""
    span = t1 - t0
    if span <= 0.0:
        return 0, 0.0
    n = max(1, math.ceil(span / max_step_s - 1e-9))
    return n, span / n
