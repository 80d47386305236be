"""The 3-DOF vessel of SPEC §2 integrated with fixed-step RK4.

State (x, y, ψ, u, v, r): pose in `odom` (ENU) [m, m, rad], body velocities in `base_link`
[m/s, m/s, rad/s]. Inputs: τ_u [N], τ_r [N·m] (normalized on reduced vessels), held over
each step. Wind is a world-frame force rotated into the body frame; the current is a
world-frame velocity, and damping acts on the velocity relative to the water.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from heol_usv_ros.vessel import VesselParams

from .disturbances import Environment

State = tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class ActuatorLimits:
    """Bounds on the applied commands: τ_u in [surge_force_min, surge_force_max] [N],
    |τ_r| <= yaw_moment_max [N·m]."""

    surge_force_max: float = math.inf
    surge_force_min: float = -math.inf
    yaw_moment_max: float = math.inf

    def clip(self, tau_u: float, tau_r: float) -> tuple[float, float]:
        tau_u = min(self.surge_force_max, max(self.surge_force_min, tau_u))
        tau_r = min(self.yaw_moment_max, max(-self.yaw_moment_max, tau_r))
        return tau_u, tau_r


class VesselSimulator:
    """Integrates the vessel with RK4 at a fixed step; `step` advances one control period."""

    def __init__(self, params: VesselParams, state: State, env: Environment | None = None,
                 limits: ActuatorLimits | None = None, t0: float = 0.0):
        self.params = params
        self.env = env or Environment()
        self.limits = limits or ActuatorLimits()
        self.state: State = tuple(float(v) for v in state)  # type: ignore[assignment]
        self.t = float(t0)
        self._rng = np.random.default_rng(self.env.noise.seed)

    def derivatives(self, t: float, s: State, tau_u: float, tau_r: float) -> State:
        """ṡ at time t for state s under τ_u [N], τ_r [N·m]."""
        p = self.params
        _, _, psi, u, v, r = s
        c, sn = math.cos(psi), math.sin(psi)
        wind = self.env.wind.force(t)
        cur = self.env.current
        # World-frame vectors into the body frame: Rᵀ(ψ)·(X, Y).
        fu = wind.real * c + wind.imag * sn
        fv = -wind.real * sn + wind.imag * c
        ur = u - (cur.real * c + cur.imag * sn)
        vr = v - (-cur.real * sn + cur.imag * c)
        return (
            u * c - v * sn,
            u * sn + v * c,
            r,
            (tau_u + fu) / p.m_u + p.a * v * r - p.beta_u * ur,
            fv / p.m_v + p.b * u * r - p.beta_v * vr,
            tau_r / p.I_r + p.c * u * v - p.gamma * r,
        )

    def step(self, tau_u: float, tau_r: float, h: float) -> State:
        """Advance h [s] with the commands clipped to the limits and held; returns the state."""
        tau_u, tau_r = self.limits.clip(tau_u, tau_r)
        f, t, s = self.derivatives, self.t, self.state
        k1 = f(t, s, tau_u, tau_r)
        h2 = 0.5 * h
        k2 = f(t + h2, tuple(a + h2 * b for a, b in zip(s, k1)), tau_u, tau_r)
        k3 = f(t + h2, tuple(a + h2 * b for a, b in zip(s, k2)), tau_u, tau_r)
        k4 = f(t + h, tuple(a + h * b for a, b in zip(s, k3)), tau_u, tau_r)
        h6 = h / 6.0
        self.state = tuple(a + h6 * (b1 + 2.0 * (b2 + b3) + b4)
                           for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4))  # type: ignore
        self.t = t + h
        return self.state

    def measure(self) -> State:
        """The state as a sensor reports it (with the configured Gaussian noise)."""
        n = self.env.noise
        if not n.active:
            return self.state
        e = self._rng.standard_normal(6)
        x, y, psi, u, v, r = self.state
        return (x + n.position_std * e[0], y + n.position_std * e[1],
                psi + n.heading_std * e[2], u + n.velocity_std * e[3],
                v + n.velocity_std * e[4], r + n.yaw_rate_std * e[5])

    def disturbance_world(self, t: float | None = None) -> complex:
        """True disturbance acceleration R(ψ)(δ_u, δ_v) [m/s²], world frame, at time t.

        Wind only (δ = wind/m); on the hovercraft this is exactly what F̂ estimates.
        """
        t = self.t if t is None else t
        wind = self.env.wind.force(t)
        p = self.params
        if p.m_u == p.m_v:
            return wind / p.m_u
        psi = self.state[2]
        c, sn = math.cos(psi), math.sin(psi)
        du = (wind.real * c + wind.imag * sn) / p.m_u
        dv = (-wind.real * sn + wind.imag * c) / p.m_v
        return complex(du * c - dv * sn, du * sn + dv * c)
