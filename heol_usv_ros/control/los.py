"""Line-of-sight path following with a PID surge-speed loop (baseline, Fossen's handbook §12).

The path is the reference's track, sampled densely; time along it is ignored (path
following, not trajectory tracking). Each step: the closest point of the path ahead of the
last one, its tangent angle π_p and the signed cross-track error y_e (> 0 left of the path);
then the lookahead-based steering law

    ψ* = π_p − atan(y_e / Δ)                                        (Δ [m] lookahead)

and the surge force τ_u = m_u (β_u u_d + k_p ũ + k_i ∫ũ), ũ = u_d − u, with the desired
speed u_d the path's speed at that point. The heading loop is the autopilot's (PID for
this baseline). It implements the guidance interface (`control.interface.Guidance`); as
path following, `step` uses the reference's track (from `set_reference`), not the reference
position, velocity and acceleration it is handed, which serve the error it reports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from heol_usv_ros.control.command import GuidanceCommand
from heol_usv_ros.control.flatness import HeadingSetpoint
from heol_usv_ros.control.interface import EstimateCounts
from heol_usv_ros.control.safety import state_problem
from heol_usv_ros.declare import NO_LIMIT, declared
from heol_usv_ros.validation import ConfigError, require_declared


@dataclass(frozen=True)
class LosParams:
    """lookahead_m Δ [m]; kp_u [1/s], ki_u [1/s²] surge-speed PI gains (with the β_u u_d
    feed-forward and the m_u mass that make it a PID on the speed error); beta_u [1/s];
    m_u [kg]; surge_force_max / min [N]; path_step_s [s] sampling of the path;
    search_ahead_m [m] how far along the path the closest point is looked for."""

    lookahead_m: float = declared(5.0, "lookahead distance Delta [m] of the LOS law",
                                  1e-3, 1e4)
    kp_u: float = declared(2.0, "surge-speed proportional gain [1/s]", 0.0, 1e4)
    ki_u: float = declared(1.0, "surge-speed integral gain [1/s^2]", 0.0, 1e4)
    beta_u: float = declared(10.0, "surge damping beta_u [1/s] (speed feed-forward), > 0",
                             1e-4, 1e4)
    m_u: float = declared(1.0, "surge mass m_u [kg] (1 for reduced-parameter vessels)",
                          1e-6, 1e9)
    surge_force_max: float = declared(NO_LIMIT, "largest forward tau_u [N]: the vessel's "
                                      "(1e7: none declared)", 1e-3, NO_LIMIT)
    surge_force_min: float = declared(-NO_LIMIT, "largest reverse tau_u [N], negative: the "
                                      "vessel's (-1e7: none declared)", -NO_LIMIT, -1e-3)
    period_s: float = declared(0.01, "control period [s]: the odometry period", 1e-4, 10.0)
    path_step_s: float = declared(0.05, "sampling of the reference's track [s]", 1e-3, 10.0)
    search_ahead_m: float = declared(20.0, "how far along the track the closest point is "
                                     "searched [m]", 1e-3, 1e5)

    def validated(self) -> LosParams:
        require_declared(self)
        if not self.kp_u > 0.0:
            raise ConfigError(f"kp_u: must be > 0 (a speed loop), got {self.kp_u}")
        return self


class LosGuidance:
    """LOS steering + PID surge speed along the track of a reference (baseline)."""

    def __init__(self, params: LosParams, reference=None, t_start: float = 0.0,
                 t_end: float = 0.0):
        self.params = params.validated()
        self.path = np.zeros(0, dtype=complex)
        self.speed = np.zeros(0)
        self._heading = HeadingSetpoint()
        self.refused = 0
        self.cross_track = 0.0
        self.reset()
        if reference is not None:
            self.set_reference(reference, t_start, t_end)

    def set_reference(self, reference, t_start: float, t_end: float) -> None:
        """Sample the track of `reference` (anything with `sample(t)`) over [t_start, t_end]."""
        times = np.arange(t_start, t_end + 1e-9, self.params.path_step_s)
        samples = [reference.sample(float(t)) for t in times]
        self.path = np.array([s[0] for s in samples], dtype=complex)
        self.speed = np.array([abs(s[1]) for s in samples])
        # Path samples per metre of search, once (not in the 100 Hz step).
        spacing = max(float(np.mean(self.speed)) * self.params.path_step_s, 1e-6) \
            if len(self.speed) else 1.0
        self._search_samples = int(self.params.search_ahead_m / spacing) + 2
        self._i = 0

    def reset(self) -> None:
        """Forget the speed integral and the branch of the path the vessel was on."""
        self._i = 0
        self._integral = 0.0
        self._t_prev = None

    def set_params(self, params: LosParams) -> None:
        self.params = params.validated()

    def diagnostics(self) -> dict[str, str]:
        """Counters for /diagnostics."""
        return {"refused_samples": str(self.refused),
                "cross_track_m": f"{self.cross_track:.3f}"}

    def _closest(self, zeta: complex) -> tuple[int, float, complex]:
        """(segment index, fraction along it, closest point), searched from the last one
        on: at a crossing of the path (figure-eight) the vessel keeps its branch."""
        i0 = max(0, self._i - 2)
        i1 = min(len(self.path) - 1, self._i + self._search_samples)
        a, b = self.path[i0:i1], self.path[i0 + 1:i1 + 1]
        seg = b - a
        length2 = np.maximum(np.abs(seg) ** 2, 1e-18)
        s = np.clip(((zeta - a) * seg.conjugate()).real / length2, 0.0, 1.0)
        points = a + s * seg
        k = int(np.argmin(np.abs(zeta - points)))
        return i0 + k, float(s[k]), complex(points[k])

    def reference_time(self, t: float) -> float:
        return t

    #: LOS compensates no latency.
    odom_latency_s = 0.0

    def estimate_counts(self) -> EstimateCounts:
        return EstimateCounts(False, 0, 0)  # no disturbance estimate

    def describe(self) -> str:
        p = self.params
        return (f"line of sight, lookahead {p.lookahead_m} m, surge speed PI kp {p.kp_u} "
                f"1/s, ki {p.ki_u} 1/s^2")

    def step(self, t: float, x: float, y: float, psi: float, u: float, v: float,
             ref_position: complex, ref_velocity: complex, ref_acceleration: complex,
             r: float = 0.0) -> GuidanceCommand:
        problem = state_problem(t, x, y, psi, u, v)
        p = self.params
        if problem is not None or len(self.path) < 2:
            self.refused += 1
            held = self._heading.psi_ref if self._heading.psi_ref is not None else 0.0
            reason = f"rejected input: {problem or 'no reference track yet'}"
            return GuidanceCommand(t, 0.0, 0.0, held, 0j, 0j, 0j, False, None, False, reason)
        zeta = complex(x, y)
        i, s, closest = self._closest(zeta)
        self._i = i
        tangent = self.path[i + 1] - self.path[i]
        pi_p = math.atan2(tangent.imag, tangent.real)
        # Signed cross-track error, > 0 when the vessel is left of the path.
        y_e = ((zeta - closest) * tangent.conjugate()).imag / max(abs(tangent), 1e-12)
        self.cross_track = y_e
        psi_ref = self._heading.update(
            complex(math.cos(pi_p - math.atan(y_e / p.lookahead_m)),
                    math.sin(pi_p - math.atan(y_e / p.lookahead_m))), psi)
        u_d = (1.0 - s) * self.speed[i] + s * self.speed[i + 1]
        err = u_d - u
        dt = t - self._t_prev if self._t_prev is not None else 0.0
        self._t_prev = t
        integral = self._integral + (dt * err if 0.0 < dt <= 1.5 * p.period_s else 0.0)
        tau_u = p.m_u * (p.beta_u * u_d + p.kp_u * err + p.ki_u * integral)
        saturated = not (p.surge_force_min <= tau_u <= p.surge_force_max)
        if saturated:  # conditional integration: no windup against the limits
            tau_u = min(p.surge_force_max, max(p.surge_force_min, tau_u))
        else:
            self._integral = integral
        return GuidanceCommand(t, tau_u / p.m_u, tau_u, psi_ref, 0j, 0j, ref_position - zeta,
                               saturated, None)
