"""HEOL guidance (SPEC §4): flatness feedforward closed by an iPD per axis.

Reference and state in, (F_u*, ψ*) out. The same object runs in the offline simulator and
in the `guidance` node, one `step` per odometry sample. Planar vectors are complex x + iy
in the world frame `odom`; both axes share the gains (K_p^x = K_p^y, as in the paper).

Controllers (`law`):
- ``heol``: iPD, w = ζ̈* + K_p e + K_d ė − F̂, F̂ from the algebraic estimator on ζ.
- ``heol-riachy``: Riachy's variant, w = ζ̈* + K_p e + Ĝ, Ĝ estimated on Y = e + K_d ∫e.
- ``pd``: flatness + PD, no estimate (baseline).
- ``pid``: flatness + PID (baseline), gains K_p_pid, K_d_pid, K_i_pid.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .estimator import GAP_POLICIES, AlgebraicEstimator, window_samples
from .flatness import HeadingSetpoint
from .safety import reference_problem, state_problem
from .validation import ConfigError, dataclass_from_dict

LAWS = ("heol", "heol-riachy", "pd", "pid")


@dataclass(frozen=True)
class GuidanceParams:
    """Tunables of the outer loop, with units.

    beta [1/s] damping of the hovercraft model (β_u on other vessels); Kp [1/s²], Kd [1/s]
    iPD gains; window_s [s] estimator window T; period_s [s] control period T_s;
    Kp_pid [1/s²], Kd_pid [1/s], Ki_pid [1/s³] PID baseline gains (triple pole at −1);
    q_min [m/s²] below which ψ* is held; m_u [kg] turns F_u into τ_u = m_u F_u;
    surge_force_max / surge_force_min [N] limits on τ_u*; velocity_feedforward
    "reference" (ζ̇*, the paper's choice) or "measured".
    """

    law: str = "heol"
    beta: float = 10.0
    Kp: float = 1.0
    Kd: float = 2.0
    window_s: float = 0.1
    period_s: float = 0.01
    Kp_pid: float = 3.0
    Kd_pid: float = 3.0
    Ki_pid: float = 1.0
    q_min: float = 1e-3
    m_u: float = 1.0
    surge_force_max: float = math.inf
    surge_force_min: float = -math.inf
    velocity_feedforward: str = "reference"
    gap_policy: str = "bridge"
    actuator_lag_s: float = 0.0

    def validated(self) -> GuidanceParams:
        """Self, or ConfigError naming the first bad field."""
        if self.law not in LAWS:
            raise ConfigError(f"law: {self.law!r} is not one of {', '.join(LAWS)}")
        if self.velocity_feedforward not in ("reference", "measured"):
            raise ConfigError(
                f"velocity_feedforward: {self.velocity_feedforward!r} is not reference or measured"
            )
        if self.gap_policy not in GAP_POLICIES:
            raise ConfigError(
                f"gap_policy: {self.gap_policy!r} is not one of {', '.join(GAP_POLICIES)}")
        for name in ("beta", "Kp", "Kd", "window_s", "period_s", "Kp_pid", "Kd_pid", "Ki_pid",
                     "q_min", "m_u", "surge_force_max", "surge_force_min", "actuator_lag_s"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
                raise ConfigError(f"{name}: expected a number, got {value!r}")
        for name in ("beta", "q_min", "actuator_lag_s"):
            if getattr(self, name) < 0.0 or math.isinf(getattr(self, name)):
                raise ConfigError(f"{name}: must be finite and >= 0, got {getattr(self, name)}")
        if not (self.Kp > 0.0 and self.Kd > 0.0 and math.isfinite(self.Kp + self.Kd)):
            raise ConfigError(
                f"Kp, Kd: s² + Kd s + Kp is Hurwitz only for Kp, Kd > 0 (got {self.Kp}, {self.Kd})"
            )
        kp, kd, ki = self.Kp_pid, self.Kd_pid, self.Ki_pid
        # Routh-Hurwitz for s³ + Kd s² + Kp s + Ki.
        hurwitz = kp > 0.0 and kd > 0.0 and ki > 0.0 and kd * kp > ki
        if not (hurwitz and math.isfinite(kp + kd + ki)):
            raise ConfigError(
                f"Kp_pid, Kd_pid, Ki_pid: s³ + Kd s² + Kp s + Ki is not Hurwitz "
                f"(need all > 0 and Kd·Kp > Ki; got {kp}, {kd}, {ki})"
            )
        if not (self.m_u > 0.0 and math.isfinite(self.m_u)):
            raise ConfigError(f"m_u: must be a positive mass in kg, got {self.m_u}")
        if not self.surge_force_max > 0.0:
            raise ConfigError(f"surge_force_max: must be > 0 N, got {self.surge_force_max}")
        if not self.surge_force_min < 0.0:
            raise ConfigError(f"surge_force_min: must be < 0 N, got {self.surge_force_min}")
        try:
            window_samples(self.window_s, self.period_s)
        except ValueError as exc:
            raise ConfigError(f"window_s: {exc}") from None
        return self


def guidance_params_from_dict(data: Mapping[str, Any], base: GuidanceParams | None = None,
                              prefix: str = "controller.") -> GuidanceParams:
    """GuidanceParams from a mapping; keys absent keep the values of `base`."""
    return dataclass_from_dict(base or GuidanceParams(), data, prefix,
                               {"law": LAWS, "velocity_feedforward": ("reference", "measured"),
                                "gap_policy": GAP_POLICIES})


@dataclass(frozen=True, slots=True)
class GuidanceCommand:
    """Outputs of one guidance step.

    F_u [m/s²] normalized surge force, tau_u [N] = m_u F_u, psi_ref [rad] heading setpoint
    (unwrapped), F_hat [m/s²] disturbance estimate (world, complex), w [m/s²] Brunovský
    input actually commanded, error [m] e = ζ* − ζ, saturated: τ_u was clipped,
    event: why the estimator window restarted, if it did.
    """

    t: float
    F_u: float
    tau_u: float
    psi_ref: float
    F_hat: complex
    w: complex
    error: complex
    saturated: bool
    event: str | None


class HeolGuidance:
    """Outer loop of SPEC §4 for one vessel; call `step` once per state sample."""

    def __init__(self, params: GuidanceParams):
        self.params = params.validated()
        self._heading = HeadingSetpoint(params.q_min)
        self.refused = 0  # samples refused as implausible
        self._build()

    def _build(self) -> None:
        p = self.params
        self._estimator = AlgebraicEstimator(p.window_s, p.period_s, gap_policy=p.gap_policy)
        self._integral = 0j
        self._e_prev: complex | None = None
        self._t_prev: float | None = None
        self._F_max = p.surge_force_max / p.m_u
        self._F_min = p.surge_force_min / p.m_u
        self._w_lagged = 0j  # what the actuators deliver at the latest sample
        self._set_lag(p)

    def _set_lag(self, p: GuidanceParams) -> None:
        # w_f(s) = w + (w_f(0) − w) e^(−s/τ) over a period: its mean and its end value.
        if p.actuator_lag_s > 0.0:
            decay = math.exp(-p.period_s / p.actuator_lag_s)
            self._lag = (decay, p.actuator_lag_s / p.period_s * (1.0 - decay))
        else:
            self._lag = None

    def _delivered(self, w: complex) -> complex:
        """The w the actuators deliver, on average, over the coming period."""
        if self._lag is None:
            return w
        decay, mean = self._lag
        start = self._w_lagged - w
        self._w_lagged = w + start * decay
        return w + start * mean

    def reset(self) -> None:
        """Forget the past: empty estimator window, integrals and ψ* hold."""
        self._build()
        self._heading.reset()

    def set_params(self, params: GuidanceParams) -> None:
        """Apply new tunables; the estimator window restarts only if its taps changed."""
        params = params.validated()
        old = self.params
        self.params = params
        self._heading.q_min = params.q_min
        self._F_max = params.surge_force_max / params.m_u
        self._F_min = params.surge_force_min / params.m_u
        self._set_lag(params)
        if ((params.window_s, params.period_s, params.law, params.gap_policy)
                != (old.window_s, old.period_s, old.law, old.gap_policy)):
            self._build()

    @property
    def estimator_full(self) -> bool:
        """True once the estimator window holds N+1 samples (F̂ is live)."""
        return self._estimator.full

    @property
    def estimate_live(self) -> bool:
        """True when F̂ is an estimate (full window, or one held across a short gap)."""
        return self._estimator.live

    @property
    def window_restarts(self) -> int:
        return self._estimator.restarts

    @property
    def samples_bridged(self) -> int:
        """Single missed samples filled in without restarting the window."""
        return self._estimator.bridged

    def step(self, t: float, x: float, y: float, psi: float, u: float, v: float,
             ref_position: complex, ref_velocity: complex, ref_acceleration: complex
             ) -> GuidanceCommand:
        """One control step at time t [s] from the measured pose (x, y [m], ψ [rad], world)
        and body velocities (u, v [m/s]), with the reference ζ*, ζ̇*, ζ̈* at t."""
        problem = state_problem(t, x, y, psi, u, v) or reference_problem(
            ref_position, ref_velocity, ref_acceleration)
        if problem is not None:
            return self._refuse(t, psi, f"rejected input: {problem}")
        p = self.params
        c, s = math.cos(psi), math.sin(psi)
        zeta = complex(x, y)
        velocity = complex(u * c - v * s, u * s + v * c)
        e = ref_position - zeta
        e_dot = ref_velocity - velocity
        law = p.law
        event = None

        if law == "heol":
            restart = self._estimator.update(t, zeta)
            F_hat = self._estimator.F_hat
            w = ref_acceleration + p.Kp * e + p.Kd * e_dot - F_hat
        elif law == "heol-riachy":
            self._accumulate(t, e)
            restart = self._estimator.update(t, e + p.Kd * self._integral)
            G_hat = self._estimator.F_hat
            w = ref_acceleration + p.Kp * e + G_hat
            F_hat = p.Kd * e_dot - G_hat if self._estimator.live else 0j
        else:
            restart = None
            F_hat = 0j
            w = ref_acceleration + p.Kp * e + p.Kd * e_dot if law == "pd" else 0j
            if law == "pid":
                self._accumulate(t, e)
                w = (ref_acceleration + p.Kp_pid * e + p.Kd_pid * e_dot
                     + p.Ki_pid * self._integral)
        if restart is not None:
            event = restart.reason

        v_ff = ref_velocity if p.velocity_feedforward == "reference" else velocity
        q = w + p.beta * v_ff
        psi_ref = self._heading.update(q, psi)
        F_u = q.real * c + q.imag * s
        saturated = False
        if F_u > self._F_max or F_u < self._F_min:
            # Scale w along q so that the estimator sees the input that was really applied.
            limit = self._F_max if F_u > 0.0 else self._F_min
            q *= limit / F_u
            F_u = limit
            w = q - p.beta * v_ff
            saturated = True

        if not (math.isfinite(F_u) and math.isfinite(psi_ref) and math.isfinite(abs(F_hat))):
            return self._refuse(t, psi, "non-finite command suppressed")
        if law == "heol":
            self._estimator.push_input(self._delivered(w))
        elif law == "heol-riachy":
            self._estimator.push_input(ref_acceleration - self._delivered(w))
        return GuidanceCommand(t, F_u, p.m_u * F_u, psi_ref, F_hat, w, e, saturated, event)

    def _refuse(self, t: float, psi: float, reason: str) -> GuidanceCommand:
        """Zero surge force, heading held; the past is dropped (a fresh window follows)."""
        held = self._heading.psi_ref
        if held is None or not math.isfinite(held):
            held = psi if math.isfinite(psi) else 0.0
        self.reset()
        self._heading.psi_ref = held
        self.refused += 1
        return GuidanceCommand(t, 0.0, 0.0, held, 0j, 0j, 0j, False, reason)

    def _accumulate(self, t: float, e: complex) -> None:
        """Trapezoidal ∫e dt; time going back, or a gap longer than the window, adds nothing."""
        if self._t_prev is not None:
            dt = t - self._t_prev
            if 0.0 < dt <= self.params.window_s + 0.5 * self.params.period_s:
                self._integral += 0.5 * dt * (e + self._e_prev)
        self._t_prev = t
        self._e_prev = e
