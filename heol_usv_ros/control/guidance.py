"""HEOL guidance (SPEC §4): flatness feedforward closed by a law per axis.

Reference and state in, (F_u*, ψ*) out. The same object runs in the offline simulator and
in the `guidance` node, one `step` per odometry sample. It is handed its law (`laws.py`):
the iPD of HEOL, Riachy's variant, or a PD / PID baseline. Planar vectors are complex
x + iy in the world frame `odom`; both axes share the gains (K_p^x = K_p^y, as in the paper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from heol_usv_ros.control.command import GuidanceCommand
from heol_usv_ros.control.flatness import (
    HeadingSetpoint,
    flat_input_of,
    heading_follow,
    heading_rate_of,
    q_vector,
    surge_of,
    wrap_angle,
)
from heol_usv_ros.control.hull_fixed import HullFixedPart, course_rate, hull_lead
from heol_usv_ros.control.interface import EstimateCounts
from heol_usv_ros.control.laws import Law
from heol_usv_ros.control.position_filter import PositionFilter
from heol_usv_ros.control.prediction import Predictor
from heol_usv_ros.control.safety import reference_problem, state_problem
from heol_usv_ros.declare import NO_LIMIT, declared
from heol_usv_ros.validation import ConfigError, require_declared

FEEDFORWARDS = ("reference", "measured")


@dataclass(frozen=True)
class GuidanceParams:
    """Tunables of the flatness map and the surge limits, shared by every law."""

    beta: float = declared(10.0, "damping beta of the hovercraft model [1/s] (beta_u of the "
                           "vessel), > 0", 1e-4, 1e4)
    period_s: float = declared(0.01, "control period T_s [s]: the odometry period",
                               1e-4, 10.0)
    q_min: float = declared(1e-3, "below this norm of q [m/s^2] the heading setpoint is held",
                            0.0, 1e3)
    m_u: float = declared(1.0, "surge mass m_u = m - X_udot [kg] (1 for reduced-parameter "
                          "vessels)", 1e-6, 1e9)
    surge_force_max: float = declared(NO_LIMIT, "largest forward tau_u* [N]: the vessel's "
                                      "(1e7: none declared)", 1e-3, NO_LIMIT)
    surge_force_min: float = declared(-NO_LIMIT, "largest reverse tau_u* [N], negative: the "
                                      "vessel's (-1e7: none declared)", -NO_LIMIT, -1e-3)
    astern_below_mps: float = declared(
        math.inf, "the surge force goes astern only while the reference holds: its speed "
        "plus one second of its acceleration below this [m/s] (station keeping, a stop's "
        "end). Under way, where q points aft of the heading, the boat turns toward it with "
        "no thrust rather than backs (a join from a drifting boat, a resume); inf: astern "
        "whenever q points aft (SPEC)", 0.0, math.inf)
    velocity_feedforward: str = declared(
        "reference", "velocity in q = w + beta v: reference (the paper's) or measured")
    heading_reach_rad: float = declared(
        math.inf, "the heading error the autopilot answers in full [rad]: set it to the "
        "autopilot's heading_error_max. Where psi* is further from the heading than this, "
        "the estimator is told only what q gives along a heading at the edge of the reach "
        "(a turn still to come is not a disturbance; F_hat cannot run away chasing psi*); "
        "inf: w as computed (SPEC)", 1e-3, math.inf)
    heading_lead_s: float = declared(
        0.0, "lead of psi* on the turn [s]: psi* is sent ahead by heading_lead_s times the "
        "rate at which q turns, the steady lag k_r / k_psi of a PD heading loop behind a "
        "turn, so that the estimator need not read that lag as a disturbance (0: none, "
        "SPEC)", 0.0, 10.0)
    hold_beyond_rad: float = declared(
        math.inf, "F_hat is held at its last value while the heading is further than this "
        "from psi* [rad], and for one estimator window after: the surge force then cannot "
        "point along q (beyond pi/2 it pushes against it), so what the estimator would read "
        "is the turn and the thrust the turn takes, not the water (inf: never, SPEC)",
        1e-3, math.inf)
    cg_x_m: float = declared(
        0.0, "distance of the centre of gravity ahead of base_link [m] (behind: < 0). The "
        "estimator reads the motion of that point, which a yaw moment does not push "
        "sideways; at base_link it would read the heading loop's own sway (x_g times the "
        "yaw acceleration) as disturbance and chase it (0: base_link, SPEC; Fossen's Otter "
        "with a 25 kg payload: 0.153)", -10.0, 10.0)
    actuator_lag_s: float = declared(
        0.0, "first-order lag of the thrusters [s] (0: none); the estimator is fed the w "
        "they deliver (Fossen's Otter: 0.1)", 0.0, 10.0)
    odom_latency_s: float = declared(
        0.0, "known odometry latency [s] (measurement to command): the state is predicted "
        "to the time the command acts and the estimator's inputs are aligned with it",
        0.0, 5.0)
    velocity_std: float = declared(
        0.0, "declared odometry velocity noise [m/s], 1 sigma per axis: sets the velocity "
        "estimator's automatic window (window_s = 0), the position filter's gain and, with "
        "the velocity estimator, how fast psi* follows arg q where q is small against its "
        "noise (stopping, holding station)",
        0.0, 10.0)
    velocity_period_s: float = declared(
        0.0, "how often the odometry's velocity is a new measurement [s]: a GNSS receiver's "
        "fix period when the odometry comes faster and carries the fix's velocity between "
        "fixes (gnss_odometry publish_on: imu; 0.1 at 10 Hz). The automatic window counts "
        "one independent velocity per velocity_period_s (0: every odometry sample)",
        0.0, 10.0)
    hull_fit_s: float = declared(
        0.0, "time over which the part of F_hat fixed in the hull is fitted [s] (F_hat = "
        "F_w + e^{i psi} F_b: a mass or damping told wrong, the hull's own drag). F_hat "
        "lags F by half the estimator window (plus odom_latency_s); while the reference "
        "turns, that part is carried forward over the lag (0: no fit, SPEC)",
        0.0, 3600.0)
    position_std: float = declared(
        0.0, "declared odometry position noise [m], 1 sigma per axis; > 0 blends the "
        "position with the integrated velocity (steady-state Kalman gain, needs "
        "velocity_std > 0); 0: the position as measured", 0.0, 100.0)

    def validated(self) -> GuidanceParams:
        """Self, or ConfigError naming the first bad field."""
        if self.velocity_feedforward not in FEEDFORWARDS:
            raise ConfigError(
                f"velocity_feedforward: {self.velocity_feedforward!r} is not reference or measured"
            )
        require_declared(self)
        if self.position_std > 0.0 and not self.velocity_std > 0.0:
            raise ConfigError("position_std: the position filter needs the velocity noise "
                              "too (velocity_std > 0)")
        return self


# F̂ drifts on the outer loop's time scale (K_d / K_p = 2 s at the shipped gains): its part
# of q's rate is read through a first-order filter that slow, not from sample-to-sample noise.
FHAT_DRIFT_S = 2.0
# [s] how far ahead the reference's acceleration counts toward its speed when telling a hold
# (astern allowed) from a reference under way.
ASTERN_HORIZON_S = 1.0
# A lead is a small angle: a q that turns fast (|q| near q_min) does not swing ψ* round.
LEAD_MAX_RAD = math.pi / 4


class TurnRate:
    """The rate [rad/s] at which ψ* = arg q turns, for the heading lead: q's reference part
    ζ̈* + β ζ̇* differenced between steps (noise-free), less F̂'s slow drift."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self._t: float | None = None
        self._q_ref = 0j
        self._F_slow = 0j

    def update(self, t: float, q: complex, q_ref: complex, F_hat: complex) -> float:
        """ψ̇* [rad/s] at the step stamped t [s], from q and its reference part q_ref
        [m/s²] and the estimate F̂ [m/s²]; 0 on the first step and when time goes back."""
        last, q_ref_last, F_slow = self._t, self._q_ref, self._F_slow
        self._t, self._q_ref = t, q_ref
        if last is None or not t > last:
            self._F_slow = F_hat
            return 0.0
        dt = t - last
        self._F_slow = F_slow + (F_hat - F_slow) * min(1.0, dt / FHAT_DRIFT_S)
        q_dot = (q_ref - q_ref_last) / dt - (F_hat - self._F_slow) / FHAT_DRIFT_S
        return heading_rate_of(q, q_dot)


def _hull_fit(fit_s: float) -> HullFixedPart | None:
    """The fit of F̂'s hull-fixed part over fit_s [s]; None for 0 (SPEC: no fit)."""
    return HullFixedPart(fit_s) if fit_s > 0.0 else None


class FlatnessGuidance:
    """Outer loop of SPEC §4 for one vessel with a given law; `step` once per sample."""

    def __init__(self, params: GuidanceParams, law: Law):
        self.params = params.validated()
        self.law = law
        law.set_sensors(params.actuator_lag_s, params.velocity_std, params.velocity_period_s)
        self._heading = HeadingSetpoint(params.q_min)
        self._position = PositionFilter(params.position_std, params.velocity_std)
        self._predictor = Predictor(params.odom_latency_s, params.actuator_lag_s)
        self._turn = TurnRate()
        self._hull = _hull_fit(params.hull_fit_s)
        self.refused = 0  # samples refused as implausible
        self._limits(params)

    def _limits(self, p: GuidanceParams) -> None:
        self._F_max = p.surge_force_max / p.m_u
        self._F_min = p.surge_force_min / p.m_u
        # F̂ is bounded by the thrust's authority (the declared limit, not a tuned number).
        self.law.authority = self._F_max

    def reset(self) -> None:
        """Forget the past: the law's window and integrals, the ψ* hold."""
        self.law.reset()
        self._predictor.reset()
        self._heading.reset()
        self._turn.reset()
        if self._hull is not None:
            self._hull.reset()

    def reference_time(self, t: float) -> float:
        """When the command computed from the sample stamped t acts [s]: where to
        evaluate the reference."""
        return t + self.params.odom_latency_s

    @property
    def odom_latency_s(self) -> float:
        return self.params.odom_latency_s

    def set_reference(self, reference, t_start: float, t_end: float) -> None:
        """Trajectory tracking evaluates the reference each step: nothing to keep."""

    def estimate_counts(self) -> EstimateCounts:
        law = self.law
        return EstimateCounts(law.estimates, law.restarts, law.bounded)

    def describe(self) -> str:
        g, law = self.params, self.law
        gains = ", ".join(f"{f.name} {getattr(law.params, f.name)}" for f in fields(law.params))
        window = f"; estimator window {law.window_s:g} s" if law.estimates else ""
        if law.estimates and law.window_across_s != law.window_s:
            window += f" along the heading, {law.window_across_s:g} s across it"
        if law.q_noise > 0.0:
            window += f"; psi* follows arg q through its noise {law.q_noise:.3g} m/s^2"
        return (f"law {law.name}: {gains}{window}; beta {g.beta} 1/s at {g.period_s} s, "
                f"odometry latency {g.odom_latency_s} s")

    def set_params(self, params: GuidanceParams, law: Law | None = None) -> None:
        """Apply new tunables (and a new law, if given: its window starts empty)."""
        params = params.validated()
        if law is not None:
            self.law = law
        elif params.period_s != self.params.period_s:
            raise ConfigError("period_s: a new control period needs a new law (its taps)")
        self.params = params
        self._heading.q_min = params.q_min
        self.law.set_sensors(params.actuator_lag_s, params.velocity_std,
                             params.velocity_period_s)
        if (params.position_std, params.velocity_std) != (
                self._position.position_std, self._position.velocity_std):
            self._position = PositionFilter(params.position_std, params.velocity_std)
        if (params.odom_latency_s, params.actuator_lag_s) != (
                self._predictor.latency_s, self._predictor.lag_s):
            self._predictor = Predictor(params.odom_latency_s, params.actuator_lag_s)
        if params.hull_fit_s != (self._hull.fit_s if self._hull else 0.0):
            self._hull = _hull_fit(params.hull_fit_s)
        self._limits(params)

    def diagnostics(self) -> dict[str, str]:
        """Counters for /diagnostics, and what the hull fit carries where it runs."""
        out = {"window_restarts": str(self.law.restarts),
               "samples_bridged": str(self.law.bridged),
               "refused_samples": str(self.refused)}
        if self._hull is not None:
            out.update(self._hull.diagnostics())
        return out

    def step(self, t: float, x: float, y: float, psi: float, u: float, v: float,
             ref_position: complex, ref_velocity: complex, ref_acceleration: complex,
             r: float = 0.0) -> GuidanceCommand:
        """One control step from the sample stamped t [s]: measured pose (x, y [m], ψ [rad],
        world), body velocities (u, v [m/s]) and yaw rate r [rad/s], with the reference
        ζ*, ζ̇*, ζ̈* at `reference_time(t)`."""
        problem = state_problem(t, x, y, psi, u, v) or reference_problem(
            ref_position, ref_velocity, ref_acceleration)
        if problem is not None or not math.isfinite(r):
            return self._refuse(t, psi, f"rejected input: {problem or 'yaw rate not finite'}")
        p = self.params
        c, s = math.cos(psi), math.sin(psi)
        velocity = complex(u * c - v * s, u * s + v * c)
        zeta = self._position.update(t, complex(x, y), velocity)
        # The estimator watches the centre of gravity: base_link's sway under a yaw moment
        # (−x_g ṙ) is the heading loop's doing, not the water's.
        lever = p.cg_x_m * complex(c, s)
        law = self.law
        L = p.odom_latency_s
        if L > 0.0:
            # Predict the state to the time the command acts: the inputs in flight (sent,
            # not yet visible in the odometry) through the actuators' lag, plus F̂; the
            # heading turns at r.
            zeta_p, velocity_p = self._predictor.predict(t, zeta, velocity)
            zeta_p += 0.5 * L * L * law.F_hat
            velocity_p += L * law.F_hat
            psi = psi + L * r
            c, s = math.cos(psi), math.sin(psi)
        else:
            zeta_p, velocity_p = zeta, velocity
        e = ref_position - zeta_p
        held = self._hold(t, psi)
        heading = complex(c, s)
        w, event = law.command(t, zeta + lever, velocity + 1j * r * lever, e,
                               ref_velocity - velocity_p, ref_acceleration, heading)
        F_hat = law.F_hat
        if self._hull is not None and law.live:
            # F̂ describes the middle of its window; the command acts L after the sample.
            F_b = self._hull.F_b if held else self._hull.update(p.period_s, heading, F_hat)
            lead = hull_lead(F_b, heading, course_rate(ref_velocity, ref_acceleration),
                             0.5 * law.window_s + L, 0.5 * law.window_across_s + L)
            w -= lead
            F_hat += lead

        v_ff = ref_velocity if p.velocity_feedforward == "reference" else velocity_p
        q = q_vector(w, v_ff, p.beta)
        follow = 1.0
        if law.q_noise > 0.0:
            follow = heading_follow(abs(q), law.q_noise, law.window_across_s, p.period_s)
        psi_ref = self._heading.update(q, psi, follow)
        F_u = surge_of(q, psi)
        # A reference at rest but accelerating (a join's first instants, a drift being
        # taken out through zero speed) is under way already.
        holds = abs(ref_velocity) + ASTERN_HORIZON_S * abs(ref_acceleration)
        F_min = self._F_min if holds <= p.astern_below_mps else 0.0
        saturated = astern_withheld = False
        if F_u > self._F_max or F_u < F_min:
            # Scale w along q so that the estimator sees the input that was really applied.
            limit = self._F_max if F_u > 0.0 else F_min
            astern_withheld = F_u < 0.0 and F_min > self._F_min
            q *= limit / F_u
            F_u = limit
            w = q - p.beta * v_ff
            saturated = True

        if not (math.isfinite(F_u) and math.isfinite(psi_ref) and math.isfinite(abs(F_hat))):
            return self._refuse(t, psi, "non-finite command suppressed")
        reach = p.heading_reach_rad
        beyond = False
        if reach < math.inf:
            off = wrap_angle(psi_ref - psi)
            beyond = abs(off) > reach
            if beyond:
                # ψ* beyond the heading loop's reach: the estimator is told what q gives
                # along a heading at the edge of it (what the vessel can have done soon).
                edge = psi + math.copysign(reach, off)
                w = flat_input_of(surge_of(q, edge), edge, v_ff, p.beta)
        law.applied(t + L, w)
        self._predictor.applied(t + L, w)
        clipped = False
        if p.heading_lead_s > 0.0:
            # The heading loop lags a turn by about k_r/k_psi × the turn rate: ψ* is sent
            # that far ahead, so the loop has the heading q needs when the force acts.
            rate = self._turn.update(t, q, ref_acceleration + p.beta * ref_velocity, F_hat)
            if abs(q) >= p.q_min:
                lead = p.heading_lead_s * rate
                clipped = abs(lead) > LEAD_MAX_RAD
                psi_ref += max(-LEAD_MAX_RAD, min(LEAD_MAX_RAD, lead))
        return GuidanceCommand(t, F_u, p.m_u * F_u, psi_ref, F_hat, w, e, saturated, event,
                               law.live, None, beyond, clipped, held, astern_withheld)

    def _hold(self, t: float, psi: float) -> bool:
        """Whether F̂ is held at this step: the heading ψ [rad] further than hold_beyond_rad
        from the last ψ* (the turn still to come), or within one window of it (the window
        still holds those samples; with two windows, the along-heading one: held for the
        across one, told m_u × 2 gave 3.0 cm against 2.0 on S3). The estimator cannot tell a
        vessel that has not yet turned from water that pushes it: held, F̂ cannot run away
        while the vessel turns."""
        law, last, bound = self.law, self._heading.psi_ref, self.params.hold_beyond_rad
        if bound == math.inf or not law.estimates:
            return False
        if last is not None and abs(wrap_angle(last - psi)) > bound:
            law.hold_until = t + law.window_s
        return law.live and t <= law.hold_until

    def _refuse(self, t: float, psi: float, reason: str) -> GuidanceCommand:
        """Zero surge force, heading held; the past is dropped (a fresh window follows)."""
        held = self._heading.psi_ref
        if held is None or not math.isfinite(held):
            held = psi if math.isfinite(psi) else 0.0
        self.reset()
        self._heading.psi_ref = held
        self.refused += 1
        return GuidanceCommand(t, 0.0, 0.0, held, 0j, 0j, 0j, False, None, False, reason)
