"""The 3-DOF vessel of SPEC §2 integrated with fixed-step RK4.

State (x, y, ψ, u, v, r): pose in `odom` (ENU) [m, m, rad], body velocities in `base_link`
[m/s, m/s, rad/s]. Inputs: τ_u [N], τ_r [N·m] (normalized on reduced vessels), held over
each step. Wind is a world-frame force rotated into the body frame; the current is a
world-frame velocity, and damping acts on the velocity relative to the water.

A vessel with twin thrusters is driven by the thrusts (T_L, T_R) [N] (a wrench command is
allocated first: yaw before surge, or as a plain driver does, `plain_driver_speeds`):
each propeller speed follows its command with a first-order lag, which is integrated
exactly over the step (the propellers do not depend on the hull's state), and the RK4
stages see the thrust at their own time.
"""

from __future__ import annotations

import cmath
import math

import numpy as np

from heol_usv_ros.model.thrusters import (
    ActuatorLimits,
    TwinThrusters,
    allocate,
    propeller_speed,
    thrust_of_speed,
    wrench,
)
from heol_usv_ros.model.vessel import VesselParams
from sim_node.receiver import CarriedFix

from .environment import Environment
from .timeline import substeps

State = tuple[float, float, float, float, float, float]


def plain_driver_speeds(tau_u: float, tau_r: float, th: TwinThrusters
                        ) -> tuple[float, float]:
    """Propeller speeds (n_L, n_R) [rad/s] a plain vessel driver gives for the wrench
    (τ_u [N], τ_r [N·m]), as otter.py's `controlAllocation` does: the exact inverse of
    T = k_pos n|n| for both directions (so astern gives k_neg/k_pos of the thrust asked),
    no yaw priority, the speeds then clipped to the propellers' limits."""
    if not (math.isfinite(tau_u) and math.isfinite(tau_r)):
        return 0.0, 0.0
    n_max = math.sqrt(th.thrust_max_n / th.k_pos)
    n_min = -math.sqrt(-th.thrust_min_n / th.k_neg)
    out = []
    for thrust in (0.5 * tau_u - 0.5 * tau_r / th.arm_m, 0.5 * tau_u + 0.5 * tau_r / th.arm_m):
        n = math.copysign(math.sqrt(abs(thrust) / th.k_pos), thrust)
        out.append(min(n_max, max(n_min, n)))
    return out[0], out[1]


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
        fix_period_s = self.env.noise.fix_period_s
        self._receiver = CarriedFix(fix_period_s) if fix_period_s > 0.0 else None
        self.propeller_speeds = (0.0, 0.0)  # [rad/s] (left, right), thruster vessels only
        self.thrust_command = (0.0, 0.0)  # [N] (left, right), the latest
        self.applied_wrench = (0.0, 0.0)  # (τ_u, τ_r) commanded for the latest step, limited
        self._drop_rng = np.random.default_rng(self.env.dropout.seed)
        self._wind_last: tuple[float, complex] | None = None

    def wind_at(self, t: float) -> complex:
        """The wind force [N] at t [s], world frame (`Wind.force`). RK4's two middle stages,
        and the log's disturbance and the next step's start, ask the same instant: the last
        answer is kept (a third of the simulator's time went into the sines)."""
        last = self._wind_last
        if last is not None and last[0] == t:
            return last[1]
        wind = self.env.wind.force(t)
        self._wind_last = (t, wind)
        return wind

    def derivatives(self, t: float, s: State, tau_u: float, tau_r: float) -> State:
        """ṡ at time t for state s under τ_u [N], τ_r [N·m]."""
        return self._rates(t, s[2], s[3], s[4], s[5], tau_u, tau_r)

    def _rates(self, t: float, psi: float, u: float, v: float, r: float,
               tau_u: float, tau_r: float) -> State:
        # The position does not enter the dynamics: RK4 stages only need (ψ, u, v, r).
        p = self.params
        c, sn = math.cos(psi), math.sin(psi)
        wind = self.wind_at(t)
        cur = self.env.current
        # World-frame vectors into the body frame: Rᵀ(ψ)·(X, Y).
        wx, wy, cx, cy = wind.real, wind.imag, cur.real, cur.imag
        fu = wx * c + wy * sn
        fv = -wx * sn + wy * c
        ur = u - (cx * c + cy * sn)
        vr = v - (-cx * sn + cy * c)
        return (
            u * c - v * sn,
            u * sn + v * c,
            r,
            (tau_u + fu) / p.m_u + p.a * v * r - p.beta_u * ur,
            fv / p.m_v + p.b * u * r - p.beta_v * vr,
            tau_r / p.I_r + p.c * u * v - p.gamma * r - p.gamma_rr * abs(r) * r,
        )

    def step(self, tau_u: float, tau_r: float, h: float) -> State:
        """Advance h [s] with the commands clipped to the limits and held; returns the state.

        On a thruster vessel the wrench is allocated to the propellers first."""
        th = self.params.thrusters
        if th is not None and self.params.driver == "plain":
            return self.step_speeds(plain_driver_speeds(tau_u, tau_r, th), h)
        if th is not None:
            return self.step_thrusters(*allocate(tau_u, tau_r, th), h)
        tau_u, tau_r = self.limits.clip(tau_u, tau_r)
        self.applied_wrench = (tau_u, tau_r)
        return self._rk4(((tau_u, tau_r),) * 3, h)

    def driver_thrusts(self, tau_u: float, tau_r: float) -> tuple[float, float]:
        """(T_L, T_R) [N] the vessel's own driver makes of a wrench command (thruster
        vessels: yaw first, or plain)."""
        th = self.params.thrusters
        if self.params.driver == "plain":
            n = plain_driver_speeds(tau_u, tau_r, th)
            return thrust_of_speed(n[0], th), thrust_of_speed(n[1], th)
        return allocate(tau_u, tau_r, th)

    def advance(self, t_to: float, commands: tuple[float, float], max_step_s: float,
                thrusters: bool = False) -> State:
        """Integrate from `t` to t_to [s] in equal RK4 steps of at most max_step_s, with
        `commands` held: (τ_u, τ_r), or the thrusts (T_L, T_R) when `thrusters`."""
        span = t_to - self.t
        if span <= 0.0:
            return self.state
        step = self.step_thrusters if thrusters else self.step
        if span <= max_step_s * (1.0 + 1e-9):  # the usual case: one step per period
            step(commands[0], commands[1], span)
        else:
            n, h = substeps(self.t, t_to, max_step_s)
            for _ in range(n):
                step(commands[0], commands[1], h)
        self.t = t_to  # no drift from summing h
        return self.state

    def step_thrusters(self, left: float, right: float, h: float) -> State:
        """Advance h [s] with the thrust commands (T_L, T_R) [N] held (clipped to the limits)."""
        th = self.params.thrusters
        if th is None:
            raise ValueError("this vessel has no thrusters: use step(tau_u, tau_r, h)")
        if not (math.isfinite(left) and math.isfinite(right)):
            left = right = 0.0
        return self.step_speeds((propeller_speed(left, th), propeller_speed(right, th)), h)

    def step_speeds(self, n_cmd: tuple[float, float], h: float) -> State:
        """Advance h [s] with the propeller speed commands (n_L, n_R) [rad/s] held."""
        th = self.params.thrusters
        self.thrust_command = (thrust_of_speed(n_cmd[0], th), thrust_of_speed(n_cmd[1], th))
        self.applied_wrench = wrench(*self.thrust_command, th)
        (n0l, n0r), (ncl, ncr) = self.propeller_speeds, n_cmd
        T = th.time_constant_s
        taus = []
        for s in (0.0, 0.5 * h, h):  # the speeds relax to the command (first order, T)
            decay = math.exp(-s / T) if T > 0.0 else 0.0
            nl, nr = ncl + (n0l - ncl) * decay, ncr + (n0r - ncr) * decay
            taus.append(wrench(thrust_of_speed(nl, th), thrust_of_speed(nr, th), th))
        self.propeller_speeds = (nl, nr)  # at h
        return self._rk4(tuple(taus), h)

    def _rk4(self, taus: tuple, h: float) -> State:
        """One RK4 step; taus = the (τ_u, τ_r) at the start, middle and end of the step."""
        (tu0, tr0), (tu1, tr1), (tu2, tr2) = taus
        f, t = self._rates, self.t
        x, y, psi, u, v, r = self.state
        h2 = 0.5 * h
        x1, y1, p1, u1, v1, r1 = f(t, psi, u, v, r, tu0, tr0)
        x2, y2, p2, u2, v2, r2 = f(t + h2, psi + h2 * p1, u + h2 * u1, v + h2 * v1, r + h2 * r1,
                                   tu1, tr1)
        x3, y3, p3, u3, v3, r3 = f(t + h2, psi + h2 * p2, u + h2 * u2, v + h2 * v2, r + h2 * r2,
                                   tu1, tr1)
        x4, y4, p4, u4, v4, r4 = f(t + h, psi + h * p3, u + h * u3, v + h * v3, r + h * r3,
                                   tu2, tr2)
        h6 = h / 6.0
        self.state = (
            x + h6 * (x1 + 2.0 * (x2 + x3) + x4),
            y + h6 * (y1 + 2.0 * (y2 + y3) + y4),
            psi + h6 * (p1 + 2.0 * (p2 + p3) + p4),
            u + h6 * (u1 + 2.0 * (u2 + u3) + u4),
            v + h6 * (v1 + 2.0 * (v2 + v3) + v4),
            r + h6 * (r1 + 2.0 * (r2 + r3) + r4),
        )
        self.t = t + h
        return self.state

    def measure(self) -> State:
        """The state as a sensor reports it (with the configured Gaussian noise; with a
        receiver's fix period, its position and velocity carried between fixes)."""
        n = self.env.noise
        if not n.active and self._receiver is None:
            return self.state
        e = self._rng.standard_normal(6)
        x, y, psi, u, v, r = self.state
        measured = (x + n.position_std * e[0], y + n.position_std * e[1],
                    psi + n.heading_std * e[2], u + n.velocity_std * e[3],
                    v + n.velocity_std * e[4], r + n.yaw_rate_std * e[5])
        if self._receiver is None:
            return measured
        psi_m, r_m = measured[2], measured[5]
        heading = cmath.exp(1j * psi)
        p, v_world = self._receiver.sample(self.t, complex(measured[0], measured[1]),
                                           complex(measured[3], measured[4]) * heading, r_m)
        v_body = v_world * cmath.exp(-1j * psi_m)  # as the adapter turns it: by its yaw
        return (p.real, p.imag, psi_m, v_body.real, v_body.imag, r_m)

    def odom_dropped(self) -> bool:
        """Whether this step's odometry message is lost (one draw per step, seeded)."""
        p = self.env.dropout.probability
        return p > 0.0 and bool(self._drop_rng.random() < p)

    def disturbance_world(self, t: float | None = None) -> complex:
        """True disturbance acceleration R(ψ)(δ_u, δ_v) [m/s²], world frame, at time t.

        Wind only (δ = wind/m); on the hovercraft this is exactly what F̂ estimates.
        """
        t = self.t if t is None else t
        wind = self.wind_at(t)
        p = self.params
        if p.m_u == p.m_v:
            return wind / p.m_u
        psi = self.state[2]
        c, sn = math.cos(psi), math.sin(psi)
        du = (wind.real * c + wind.imag * sn) / p.m_u
        dv = (-wind.real * sn + wind.imag * c) / p.m_v
        return complex(du * c - dv * sn, du * sn + dv * c)
