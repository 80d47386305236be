"""Heading autopilots (SPEC §5): ψ* in, normalized yaw moment Γ_r [rad/s²] out.

All laws compensate the yaw damping γ r of the model ṙ = Γ_r + c u v − γ r and take the
optional feed-forward rate ψ̇* [rad/s] and acceleration ψ̈* [rad/s²] (zero by default).
τ_r = I_r Γ_r [N·m] is saturated at ±yaw_moment_max.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from heol_usv_ros.control.flatness import wrap_angle
from heol_usv_ros.control.prediction import HeadingPredictor
from heol_usv_ros.declare import NO_LIMIT, declared
from heol_usv_ros.validation import ConfigError, dataclass_from_dict, require_declared

AUTOPILOTS = ("pd", "pid", "smc")


@dataclass(frozen=True)
class AutopilotParams:
    """k_psi [1/s²], k_r [1/s] PD gains; k_i [1/s³] integral gain (pid); lambda_s [1/s]
    sliding-surface slope, k_s [rad/s²] switching gain and phi_s [rad/s] boundary layer
    (smc); gamma [1/s] yaw damping of the vessel; I_r [kg·m²]; yaw_moment_max [N·m];
    integral_limit [rad·s] anti-windup bound on ∫ψ̃ (pid); heading_error_max [rad] bound on
    the heading error ψ̃ the law acts on."""

    type: str = declared("pd", f"autopilot law: {', '.join(AUTOPILOTS)} (smc: sliding mode)")
    k_psi: float = declared(100.0, "heading gain k_psi [1/s^2] (> 0)", 0.0, 1e6)
    k_r: float = declared(20.0, "yaw-rate gain k_r [1/s] (> 0)", 0.0, 1e6)
    k_i: float = declared(0.0, "integral gain [1/s^3] (pid)", 0.0, 1e6)
    lambda_s: float = declared(10.0, "sliding surface slope [1/s] (smc)", 0.0, 1e4)
    k_s: float = declared(5.0, "switching gain [rad/s^2] (smc)", 0.0, 1e6)
    phi_s: float = declared(0.5, "boundary layer width [rad/s] (smc)", 0.0, 1e3)
    gamma: float = declared(0.0, "yaw damping gamma of the vessel [1/s], compensated",
                            0.0, 1e4)
    I_r: float = declared(1.0, "yaw inertia I_r = I_z - N_rdot [kg m^2] (1: reduced vessel)",
                          1e-6, 1e9)
    yaw_moment_max: float = declared(NO_LIMIT, "limit on abs(tau_r) [N m]: the vessel's "
                                     "(1e7: none declared)", 1e-3, NO_LIMIT)
    integral_limit: float = declared(1.0, "anti-windup bound on the heading integral "
                                     "[rad s] (pid)", 0.0, 1e3)
    heading_error_max: float = declared(
        math.inf, "bound on the heading error the law acts on [rad] (inf: none): a jump "
        "of psi* (noise where little thrust is needed, a far setpoint) then turns the "
        "vessel at about k_psi heading_error_max / k_r rad/s instead of a full-scale yaw "
        "moment that takes the surge away", 1e-3, math.inf)
    odom_latency_s: float = declared(
        0.0, "known odometry latency [s]: heading and yaw rate are predicted to the time "
        "the yaw moment acts from the moments already sent (0: none)", 0.0, 5.0)
    actuator_lag_s: float = declared(
        0.0, "first-order lag of the thrusters [s], used by the latency prediction "
        "(Fossen's Otter: 0.1)", 0.0, 10.0)

    def validated(self) -> AutopilotParams:
        if self.type not in AUTOPILOTS:
            raise ConfigError(f"type: {self.type!r} is not one of {', '.join(AUTOPILOTS)}")
        require_declared(self)
        if not (self.k_psi > 0.0 and self.k_r > 0.0):
            raise ConfigError(f"k_psi, k_r: s² + k_r s + k_psi is Hurwitz only for both > 0 "
                              f"(got {self.k_psi}, {self.k_r})")
        if self.type == "pid" and not self.k_r * self.k_psi > self.k_i:
            raise ConfigError(f"k_i: s³ + k_r s² + k_psi s + k_i is not Hurwitz for k_i={self.k_i}")
        if self.type == "smc" and not (self.lambda_s > 0.0 and self.phi_s > 0.0):
            raise ConfigError("lambda_s, phi_s: must be > 0 for the sliding-mode autopilot")
        return self


def autopilot_params_from_dict(data: Mapping[str, Any], base: AutopilotParams | None = None,
                               prefix: str = "autopilot.") -> AutopilotParams:
    """AutopilotParams from a mapping; keys absent keep the values of `base`."""
    return dataclass_from_dict(base or AutopilotParams(), data, prefix, {"type": AUTOPILOTS})


class HeadingAutopilot:
    """Γ_r from (ψ, r, ψ*); one `step` per state sample."""

    def __init__(self, params: AutopilotParams):
        self.params = params.validated()
        self._predictor = self._new_predictor()
        self._integral = 0.0
        self._t_prev: float | None = None
        self.saturated = False
        self.clipped = False  # the last step's heading error was beyond heading_error_max
        #: the last step's heading integral was held at ±integral_limit (pid): the loop's
        #: steady correction is as large as it is allowed to be
        self.integral_held = False

    def _new_predictor(self) -> HeadingPredictor:
        p = self.params
        return HeadingPredictor(p.odom_latency_s, p.actuator_lag_s, p.gamma)

    def reset(self) -> None:
        self._integral = 0.0
        self._t_prev = None
        self._predictor.reset()

    def set_params(self, params: AutopilotParams) -> None:
        old, self.params = self.params, params.validated()
        if (old.odom_latency_s, old.actuator_lag_s, old.gamma) != (
                params.odom_latency_s, params.actuator_lag_s, params.gamma):
            self._predictor = self._new_predictor()

    def step(self, t: float, psi: float, r: float, psi_ref: float,
             psi_ref_rate: float = 0.0, psi_ref_acc: float = 0.0) -> float:
        """Yaw moment τ_r [N·m] from the sample stamped t [s]: heading ψ [rad] and rate
        r [rad/s]; ψ* and its derivatives are those for t + odom_latency_s."""
        p = self.params
        if not all(map(math.isfinite, (t, psi, r, psi_ref, psi_ref_rate, psi_ref_acc))):
            self.reset()
            self.saturated = self.clipped = self.integral_held = False
            return 0.0
        psi, r = self._predictor.predict(t, psi, r)
        # Wrap each first: two huge unwrapped angles would overflow their difference.
        psi_err = wrap_angle(wrap_angle(psi) - wrap_angle(psi_ref))
        # ψ* is noisiest where |q| is small (little thrust needed): a full-scale yaw moment
        # there takes the surge away (yaw first) and lets F̂ read the shortfall.
        bound = p.heading_error_max
        self.clipped = abs(psi_err) > bound
        if self.clipped:
            psi_err = math.copysign(bound, psi_err)
        r_err = r - psi_ref_rate
        if p.type == "smc":
            s = r_err + p.lambda_s * psi_err
            sat = max(-1.0, min(1.0, s / p.phi_s))
            Gamma = psi_ref_acc + p.gamma * r - p.lambda_s * r_err - p.k_s * sat
        else:
            Gamma = psi_ref_acc + p.gamma * r - p.k_psi * psi_err - p.k_r * r_err
            if p.type == "pid":
                if self._t_prev is not None and 0.0 < t - self._t_prev < 1.0:
                    lim = p.integral_limit
                    acc = self._integral + (t - self._t_prev) * psi_err
                    self._integral = max(-lim, min(lim, acc))
                    self.integral_held = abs(acc) >= lim
                self._t_prev = t
                Gamma -= p.k_i * self._integral
        tau = p.I_r * Gamma
        if not math.isfinite(tau):  # e.g. r = 1e300 times a gain
            self.reset()
            return 0.0
        limit = p.yaw_moment_max
        self.saturated = abs(tau) > limit
        if self.saturated:
            tau = math.copysign(limit, tau)
        self._predictor.applied(t + p.odom_latency_s, tau / p.I_r)
        return tau
