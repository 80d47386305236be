"""Environmental disturbances: wind (constant or gusting), ocean current, sensor noise, lost
odometry messages (a fault to inject) and the odometry's timing (latency, stamp jitter)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from heol_usv_ros.validation import number, reject_unknown, section, vector2


@dataclass(frozen=True)
class Wind:
    """Wind force in the world frame [N] (normalized [m/s²] on reduced-parameter vessels).

    mean + gust(t), the gust a sum of `components` sinusoids with periods spread
    log-uniformly in [period_min_s, period_max_s] and seeded random phases and directions,
    scaled so that each axis has standard deviation `gust_std`. Smooth, so RK4 keeps its order.
    """

    mean: complex = 0j
    gust_std: float = 0.0
    period_min_s: float = 2.0
    period_max_s: float = 30.0
    components: int = 8
    seed: int = 0
    _omega: tuple[float, ...] = field(default=(), repr=False)
    _amp: tuple[complex, ...] = field(default=(), repr=False)
    _phase: tuple[float, ...] = field(default=(), repr=False)

    def __post_init__(self):
        if self.gust_std > 0.0:
            rng = np.random.default_rng(self.seed)
            periods = np.exp(rng.uniform(math.log(self.period_min_s), math.log(self.period_max_s),
                                         self.components))
            phases = rng.uniform(0.0, math.tau, self.components)
            directions = rng.uniform(0.0, math.tau, self.components)
            # Each component contributes amp²/2 · cos²(dir) to var(x); directions are random,
            # so on average amp²/4 per component and axis.
            amp = self.gust_std * math.sqrt(4.0 / self.components)
            object.__setattr__(self, "_omega", tuple(float(v) for v in math.tau / periods))
            object.__setattr__(self, "_phase", tuple(float(v) for v in phases))
            object.__setattr__(self, "_amp", tuple(complex(amp * math.cos(d), amp * math.sin(d))
                                                   for d in directions))

    def force(self, t: float) -> complex:
        """Wind force at time t [s], world frame, as x + iy."""
        f = self.mean
        for om, a, ph in zip(self._omega, self._amp, self._phase):
            f += a * math.sin(om * t + ph)
        return f


@dataclass(frozen=True)
class Noise:
    """Gaussian measurement noise (standard deviations), seeded for reproducibility.

    `fix_period_s` > 0: position and velocity come from a receiver that fixes that often,
    carried between fixes as gnss_odometry does (`sim_node.receiver`); heading and yaw rate
    at every sample. 0: every quantity measured at every sample."""

    position_std: float = 0.0
    heading_std: float = 0.0
    velocity_std: float = 0.0
    yaw_rate_std: float = 0.0
    seed: int = 0
    fix_period_s: float = 0.0

    @property
    def active(self) -> bool:
        return (self.position_std + self.heading_std + self.velocity_std + self.yaw_rate_std) > 0


@dataclass(frozen=True)
class Dropout:
    """Each odometry message is lost with `probability`, independently (seeded)."""

    probability: float = 0.0
    seed: int = 0


@dataclass(frozen=True)
class OdometryTiming:
    """When odometry samples are taken and when they reach the controllers [s].

    Sample k is taken at k·T + U(−stamp_jitter_s, stamp_jitter_s) and stamped with that
    time (a driver stamps its measurement time); it arrives latency_s + U(0,
    latency_jitter_s) later, never before the previous one (drivers deliver in order).
    The command computed from it acts from its arrival on. Seeded."""

    latency_s: float = 0.0
    latency_jitter_s: float = 0.0
    stamp_jitter_s: float = 0.0
    seed: int = 0

    @property
    def active(self) -> bool:
        return (self.latency_s + self.latency_jitter_s + self.stamp_jitter_s) > 0.0


@dataclass(frozen=True)
class Environment:
    """Wind, a constant ocean current [m/s] (world frame), measurement noise, dropout,
    odometry timing."""

    wind: Wind = Wind()
    current: complex = 0j
    noise: Noise = Noise()
    dropout: Dropout = Dropout()
    odometry: OdometryTiming = OdometryTiming()


def environment_from_dict(data: Mapping[str, Any], prefix: str = "disturbances.") -> Environment:
    """Parse `{wind: {mean, gust_std, ...}, current: [x, y], noise: {...}, dropout: {...}}`."""
    data = section(data, prefix.rstrip("."))
    reject_unknown(data, {"wind", "current", "noise", "dropout", "odometry"}, prefix)
    w = section(data.get("wind"), prefix + "wind")
    wp = prefix + "wind."
    reject_unknown(w, {"mean", "gust_std", "period_min_s", "period_max_s", "components", "seed"},
                   wp)
    pmin = number(w, "period_min_s", wp, default=2.0, lo=0.0, lo_open=True)
    wind = Wind(
        mean=vector2(w, "mean", wp, default=0j),
        gust_std=number(w, "gust_std", wp, default=0.0, lo=0.0),
        period_min_s=pmin,
        period_max_s=number(w, "period_max_s", wp, default=30.0, lo=pmin),
        components=int(number(w, "components", wp, default=8, lo=1, hi=256)),
        seed=int(number(w, "seed", wp, default=0, lo=0)),
    )
    n = section(data.get("noise"), prefix + "noise")
    np_ = prefix + "noise."
    reject_unknown(n, set(Noise.__dataclass_fields__), np_)
    noise = Noise(**{k: number(n, k, np_, default=0.0, lo=0.0) for k in
                     ("position_std", "heading_std", "velocity_std", "yaw_rate_std")},
                  seed=int(number(n, "seed", np_, default=0, lo=0)),
                  fix_period_s=number(n, "fix_period_s", np_, default=0.0, lo=0.0, hi=10.0))
    d = section(data.get("dropout"), prefix + "dropout")
    dp = prefix + "dropout."
    reject_unknown(d, set(Dropout.__dataclass_fields__), dp)
    dropout = Dropout(probability=number(d, "probability", dp, default=0.0, lo=0.0, hi=0.9),
                      seed=int(number(d, "seed", dp, default=0, lo=0)))
    o = section(data.get("odometry"), prefix + "odometry")
    op = prefix + "odometry."
    reject_unknown(o, set(OdometryTiming.__dataclass_fields__), op)
    timing = OdometryTiming(
        latency_s=number(o, "latency_s", op, default=0.0, lo=0.0, hi=10.0),
        latency_jitter_s=number(o, "latency_jitter_s", op, default=0.0, lo=0.0, hi=10.0),
        stamp_jitter_s=number(o, "stamp_jitter_s", op, default=0.0, lo=0.0, hi=1.0),
        seed=int(number(o, "seed", op, default=0, lo=0)))
    return Environment(wind=wind, current=vector2(data, "current", prefix, default=0j),
                       noise=noise, dropout=dropout, odometry=timing)
