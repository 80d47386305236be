"""Outer-loop laws per axis (SPEC §4): the Brunovský input w from the tracking errors.

Each law is a small strategy with its own parameter dataclass. Per control step the
guidance calls `command(t, ζ, e, ė, ζ̈*)` for w (before the flatness map and the surge
limit), then `applied(w_delivered)` with what the actuators really delivered of it, which
the estimating laws feed to their estimator. Planar vectors are complex x + iy, world frame.

- `Ipd` (``heol``): w = ζ̈* + K_p e + K_d ė − F̂, F̂ from the algebraic estimator on ζ.
- `Riachy` (``heol-riachy``): w = ζ̈* + K_p e + Ĝ, Ĝ estimated on Y = e + K_d ∫e.
- `Pd` (``pd``): flatness + PD, no estimate (baseline).
- `Pid` (``pid``): flatness + PID, no estimate (baseline, triple pole at −1 by default).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from heol_usv_ros.control.actuators import FirstOrderLag
from heol_usv_ros.control.estimator import GAP_POLICIES, AlgebraicEstimator, window_samples
from heol_usv_ros.control.velocity_estimator import (
    VelocityEstimator,
    auto_window,
    velocity_noise_of_window,
)
from heol_usv_ros.declare import declared
from heol_usv_ros.validation import ConfigError, dataclass_from_dict, require_declared

ESTIMATORS = ("position", "velocity")



def _require_hurwitz2(kp: float, kd: float) -> None:
    if not (kp > 0.0 and kd > 0.0 and math.isfinite(kp + kd)):
        raise ConfigError(
            f"Kp, Kd: s² + Kd s + Kp is Hurwitz only for Kp, Kd > 0 (got {kp}, {kd})")


@dataclass(frozen=True)
class PdParams:
    """Gains of w = ζ̈* + K_p e + K_d ė."""

    Kp: float = declared(1.0, "iPD/PD gain K_p [1/s^2]; s^2 + K_d s + K_p must be Hurwitz "
                         "(> 0)", 0.0, 1e6)
    Kd: float = declared(2.0, "iPD/PD gain K_d [1/s] (> 0)", 0.0, 1e6)

    def validated(self, period_s: float | None = None) -> PdParams:
        require_declared(self)
        _require_hurwitz2(self.Kp, self.Kd)
        return self


@dataclass(frozen=True)
class IpdParams(PdParams):
    """iPD gains and its algebraic estimator: window T [s] and what F̂ does across gaps.

    `validated(period_s)` also checks that the window spans an even number of periods."""

    window_s: float = declared(0.1, "estimator window T [s]: an even number (>= 2) of "
                               "periods", 0.0, 60.0)
    gap_policy: str = declared(
        "bridge", "position estimator: F_hat when odometry samples go missing: bridge (fill "
        "one missed sample, hold F_hat across longer gaps shorter than the window), hold, or "
        "restart (F_hat = 0 until the window refills: SPEC section 4 literally)")
    estimator: str = declared(
        "position", "position: SPEC section 4 kernel on the position (nu = 2, taps for a "
        "uniform grid); velocity: least-squares slope of the measured velocity minus the "
        "integrated input (nu = 1, SPEC section 8), exact for any stamps, for real sensors")
    fhat_std: float = declared(
        0.08, "F_hat noise [m/s^2] the automatic window (window_s = 0) aims at: T^3 = "
        "12 T_v velocity_std^2 / fhat_std^2, velocity_std the declared odometry velocity "
        "noise, T_v the period of new velocity values (the guidance's velocity_period_s, "
        "at least the control period; 0.26 s for RTK-grade 0.03 m/s at 100 Hz); psi* "
        "moves by about fhat_std / abs(q) rad (Fossen's Otter, abs(q) about 0.9: 0.04)", 1e-4, 10.0)
    fhat_std_across: float = declared(
        0.0, "F_hat noise [m/s^2] the automatic window aims at for the component of F_hat "
        "across the heading, which turns psi* (by about fhat_std_across / abs(q) rad) and "
        "reaches the track only through the heading loop; fhat_std is then the one along "
        "the heading, which the surge force answers at once (0: fhat_std for both, one "
        "window as SPEC; velocity estimator with window_s = 0 only)", 0.0, 10.0)
    fhat_max: float = declared(
        math.inf, "bound on abs(F_hat) [m/s^2] (inf: none): the largest disturbance the "
        "vessel can meet; stops F_hat running away when the vessel cannot follow the "
        "command (heading authority lost, slow or noisy odometry)", 1e-6, math.inf)

    def validated(self, period_s: float | None = None) -> IpdParams:
        super().validated(period_s)
        if self.gap_policy not in GAP_POLICIES:
            raise ConfigError(
                f"gap_policy: {self.gap_policy!r} is not one of {', '.join(GAP_POLICIES)}")
        if self.estimator not in ESTIMATORS:
            raise ConfigError(
                f"estimator: {self.estimator!r} is not one of {', '.join(ESTIMATORS)}")
        if self.fhat_std_across > 0.0 and not (self.window_s == 0.0
                                               and self.estimator == "velocity"):
            raise ConfigError("fhat_std_across: needs the automatic window (window_s: 0) "
                              "of estimator: velocity")
        if self.window_s == 0.0 and self.estimator != "velocity":
            raise ConfigError("window_s: 0 (automatic) needs estimator: velocity")
        if period_s is None or self.estimator == "velocity":
            # The velocity estimator takes any window > 0 (or 0: automatic).
            if self.estimator == "velocity" and period_s is not None and \
                    0.0 < self.window_s < 2.0 * period_s:
                raise ConfigError(f"window_s: must be 0 (automatic) or at least two "
                                  f"periods, got {self.window_s}")
            return self
        try:
            window_samples(self.window_s, period_s)
        except ValueError as exc:
            raise ConfigError(f"window_s: {exc}") from None
        return self

    def window(self, period_s: float, velocity_std: float = 0.0,
               velocity_period_s: float = 0.0) -> float:
        """The estimator window T [s]: window_s, or the automatic one (window_s = 0) for
        the declared velocity noise [m/s], new every velocity_period_s [s] (0: every
        sample)."""
        if self.window_s > 0.0:
            return self.window_s
        return auto_window(period_s, velocity_std, self.fhat_std,
                           velocity_period_s=velocity_period_s)

    def window_across(self, period_s: float, velocity_std: float = 0.0,
                      velocity_period_s: float = 0.0) -> float:
        """The window [s] of F̂'s component across the heading: the automatic one for
        fhat_std_across, or `window` itself (fhat_std_across = 0)."""
        if self.fhat_std_across <= 0.0:
            return self.window(period_s, velocity_std, velocity_period_s)
        return auto_window(period_s, velocity_std, self.fhat_std_across,
                           velocity_period_s=velocity_period_s)


@dataclass(frozen=True)
class RiachyParams(IpdParams):
    """Riachy's variant: the iPD's gains and estimator, on Y = e + K_d ∫e (position
    estimator only)."""

    def validated(self, period_s: float | None = None) -> RiachyParams:
        super().validated(period_s)
        # Checked when it is to run (with its period): a flat configuration for the
        # velocity iPD also holds Riachy's parameters.
        if period_s is not None and self.estimator != "position":
            raise ConfigError("estimator: Riachy's variant runs the position estimator only")
        return self


@dataclass(frozen=True)
class PidParams:
    """Gains of w = ζ̈* + K_p e + K_d ė + K_i ∫e (named *_pid so that one params file can
    carry them beside the iPD's)."""

    Kp_pid: float = declared(3.0, "PID baseline gain [1/s^2]", 0.0, 1e6)
    Kd_pid: float = declared(3.0, "PID baseline gain [1/s]", 0.0, 1e6)
    Ki_pid: float = declared(1.0, "PID baseline integral gain [1/s^3]", 0.0, 1e6)

    def validated(self, period_s: float | None = None) -> PidParams:
        require_declared(self)
        kp, kd, ki = self.Kp_pid, self.Kd_pid, self.Ki_pid
        # Routh-Hurwitz for s³ + Kd s² + Kp s + Ki.
        if not (kp > 0.0 and kd > 0.0 and ki > 0.0 and kd * kp > ki
                and math.isfinite(kp + kd + ki)):
            raise ConfigError(
                f"Kp_pid, Kd_pid, Ki_pid: s³ + Kd s² + Kp s + Ki is not Hurwitz "
                f"(need all > 0 and Kd·Kp > Ki; got {kp}, {kd}, {ki})")
        return self


class Law(Protocol):
    """A law of the outer loop (see the module docstring)."""

    name: str
    params: Any
    estimates: bool  # the law has an estimate F̂ of F (and an estimator window)
    F_hat: complex
    live: bool
    restarts: int
    bridged: int
    bounded: int
    hold_until: float  # [s] F̂ held at its last value up to this time (set by the guidance)
    #: [m/s²] the noise of w's measured part across the heading (F̂'s and K_d ė's, from
    #: the declared velocity noise), which turns ψ*; 0 where it is not modelled
    q_noise: float

    def command(self, t: float, zeta: complex, zeta_dot: complex, e: complex,
                e_dot: complex, a_ref: complex,
                heading: complex = 1.0 + 0.0j) -> tuple[complex, str | None]: ...

    def applied(self, t: float, w: complex) -> None: ...

    def set_sensors(self, lag_s: float, velocity_std: float,
                    velocity_period_s: float = 0.0) -> None: ...

    def reset(self) -> None: ...

    def set_params(self, params: Any) -> None: ...


class _Integral:
    """Trapezoidal ∫e dt; time going back, or a gap longer than `max_dt_s`, adds nothing."""

    def __init__(self, max_dt_s: float):
        self.max_dt_s = max_dt_s
        self.value = 0j
        self._t: float | None = None
        self._e = 0j

    def add(self, t: float, e: complex) -> complex:
        if self._t is not None and 0.0 < t - self._t <= self.max_dt_s:
            self.value += 0.5 * (t - self._t) * (e + self._e)
        self._t, self._e = t, e
        return self.value


class Pd:
    """Flatness + PD: no estimate of F."""

    name = "pd"
    estimates = False
    F_hat = 0j
    live = False
    restarts = 0
    bridged = 0
    bounded = 0
    hold_until = -math.inf  # no estimate to hold
    q_noise = 0.0  # ψ* follows arg q as the SPEC has it

    def __init__(self, params: PdParams, period_s: float, lag_s: float = 0.0):
        self.params = params.validated(period_s)
        self.period_s = period_s

    def command(self, t, zeta, zeta_dot, e, e_dot, a_ref, heading=1.0 + 0.0j):
        p = self.params
        return a_ref + p.Kp * e + p.Kd * e_dot, None

    def applied(self, t: float, w: complex) -> None:
        pass

    def set_sensors(self, lag_s: float, velocity_std: float,
                    velocity_period_s: float = 0.0) -> None:
        pass

    def reset(self) -> None:
        pass

    def set_params(self, params: Any) -> None:
        """New gains; what the law has accumulated is kept."""
        self.params = params.validated(self.period_s)


class Pid(Pd):
    """Flatness + PID: no estimate of F, an integral of e instead."""

    name = "pid"

    def __init__(self, params: PidParams, period_s: float, lag_s: float = 0.0):
        super().__init__(params, period_s, lag_s)
        self.reset()

    def reset(self) -> None:
        # A gap of more than ten periods (the default window) adds nothing to ∫e.
        self._integral = _Integral(10.5 * self.period_s)

    def command(self, t, zeta, zeta_dot, e, e_dot, a_ref, heading=1.0 + 0.0j):
        p = self.params
        integral = self._integral.add(t, e)
        return a_ref + p.Kp_pid * e + p.Kd_pid * e_dot + p.Ki_pid * integral, None


class Ipd:
    """HEOL's iPD: w = ζ̈* + K_p e + K_d ė − F̂, F̂ estimated on the position (SPEC §4) or on
    the measured velocity (SPEC §8) and the input the actuators delivered.

    `lag_s`: first-order lag of the actuators [s]. The position estimator is fed the mean
    of the lagged input over each period; the velocity estimator integrates it exactly
    from the time each command acts (`applied(t, w)`: the stamp plus a known latency).
    `velocity_std`: the declared velocity noise [m/s], new every `velocity_period_s` [s]
    (0: every sample; the automatic window follows both)."""

    name = "heol"
    estimates = True

    def __init__(self, params: IpdParams, period_s: float, lag_s: float = 0.0,
                 velocity_std: float = 0.0, velocity_period_s: float = 0.0):
        self.params = params.validated(period_s)
        self.period_s = period_s
        self.lag_s = lag_s
        self.velocity_std = velocity_std
        self.velocity_period_s = velocity_period_s
        self.reset()

    bounded = 0  # samples whose F̂ was brought back to its bound
    #: [m/s²] the largest acceleration the thrust gives (the guidance sets it from
    #: surge_force_max / m_u): an estimate beyond it could not be cancelled anyway.
    authority = math.inf

    def reset(self) -> None:
        p = self.params
        self.F_hat, self.live = 0j, False
        # [s] Until then F̂ stays at its last value while the window goes on filling (the
        # guidance sets it while what the estimator is told is not what the vessel gets).
        self.hold_until = -math.inf
        sensors = (self.period_s, self.velocity_std, self.velocity_period_s)
        self.window_s = p.window(*sensors)
        #: [s] the window of F̂'s component across the heading (window_s: one window)
        self.window_across_s = self.window_s
        self._across: VelocityEstimator | None = None
        self._lag = FirstOrderLag(self.lag_s, self.period_s)
        if p.estimator == "velocity":
            self.estimator = VelocityEstimator(self.window_s, self.period_s, self.lag_s)
            self._velocity = True
            across = p.window_across(*sensors)
            if across != self.window_s:
                self.window_across_s = across
                self._across = VelocityEstimator(across, self.period_s, self.lag_s)
        else:
            self.estimator = AlgebraicEstimator(self.window_s, self.period_s,
                                                gap_policy=p.gap_policy)
            self._velocity = False
        self.q_noise = self._q_noise()

    def _q_noise(self) -> float:
        """σ_q [m/s²]: F̂'s noise across the heading (its window's) and K_d's share of the
        velocity noise, for the velocity estimator, whose noise is known in closed form (the
        position kernel's is not modelled: SPEC's law is left as it is)."""
        if not (self._velocity and self.velocity_std > 0.0):
            return 0.0
        sigma_F = velocity_noise_of_window(self.window_across_s, self.period_s,
                                           self.velocity_std, self.velocity_period_s)
        return math.hypot(sigma_F, self.params.Kd * self.velocity_std)

    def set_sensors(self, lag_s: float, velocity_std: float,
                    velocity_period_s: float = 0.0) -> None:
        """The actuators' lag [s], the declared velocity noise [m/s] and how often the
        velocity is new [s]; the window restarts if any changed."""
        now = (lag_s, velocity_std, velocity_period_s)
        if now != (self.lag_s, self.velocity_std, self.velocity_period_s):
            self.lag_s, self.velocity_std, self.velocity_period_s = now
            self.reset()

    def set_params(self, params: IpdParams) -> None:
        """New gains; the window restarts only if the estimator, its window or gap policy
        changed."""
        old, self.params = self.params, params.validated(self.period_s)
        sensors = (self.period_s, self.velocity_std, self.velocity_period_s)
        if (params.window(*sensors), params.window_across(*sensors), params.gap_policy,
                params.estimator) != (old.window(*sensors), old.window_across(*sensors),
                                      old.gap_policy, old.estimator):
            self.reset()
        else:  # K_d may have changed: its share of ψ*'s noise with it
            self.q_noise = self._q_noise()

    @property
    def restarts(self) -> int:
        return self.estimator.restarts

    @property
    def bridged(self) -> int:
        return self.estimator.bridged

    def command(self, t, zeta, zeta_dot, e, e_dot, a_ref, heading=1.0 + 0.0j):
        est = self.estimator
        restart = est.update(t, zeta_dot if self._velocity else zeta)
        F_new, live = est.F_hat, est.live
        across = self._across
        if across is not None:
            # It restarts by itself on a gap longer than its own window (or time going back),
            # keeping the input that goes on acting; a shorter gap it bridges.
            across.update(t, zeta_dot)
            live = live and across.live
            # Along the heading e^{iψ} from the short window, across it from the long one.
            along = (F_new * heading.conjugate()).real
            side = (across.F_hat * heading.conjugate()).imag
            F_new = heading * complex(along, side) if live else 0j
        F_hat = self.F_hat if t <= self.hold_until and live else F_new
        p = self.params
        bound = min(p.fhat_max, self.authority)
        if abs(F_hat) > bound:
            F_hat *= bound / abs(F_hat)
            self.bounded += 1
        self.F_hat, self.live = F_hat, live  # plain attributes: read at every step
        w = a_ref + p.Kp * e + p.Kd * e_dot - F_hat
        return w, restart.reason if restart is not None else None

    def applied(self, t: float, w: complex) -> None:
        if self._velocity:
            self.estimator.apply(t, w)
            if self._across is not None:
                self._across.apply(t, w)
        else:
            self.estimator.push_input(self._lag.delivered(w))


class Riachy(Ipd):
    """Riachy's variant: Ÿ = ũ + G with Y = e + K_d ∫e, ũ = ζ̈* − w, G = −F + K_d ė;
    w = ζ̈* + K_p e + Ĝ. The F̂ it reports is K_d ė − Ĝ (SPEC §4)."""

    name = "heol-riachy"

    def reset(self) -> None:
        super().reset()
        self._integral = _Integral(self.params.window_s + 0.5 * self.period_s)
        self._a_ref = 0j
        self._G_hat = 0j

    def command(self, t, zeta, zeta_dot, e, e_dot, a_ref, heading=1.0 + 0.0j):
        p = self.params
        integral = self._integral.add(t, e)
        restart = self.estimator.update(t, e + p.Kd * integral)
        self.live = live = self.estimator.live
        G_hat = self._G_hat if t <= self.hold_until and live else self.estimator.F_hat
        self._G_hat = G_hat
        self._a_ref = a_ref
        self.F_hat = p.Kd * e_dot - G_hat if self.live else 0j
        return a_ref + p.Kp * e + G_hat, restart.reason if restart is not None else None

    def applied(self, t: float, w: complex) -> None:
        self.estimator.push_input(self._a_ref - self._lag.delivered(w))


#: law name -> (strategy class, its parameter dataclass)
LAWS: dict[str, tuple[type, type]] = {
    "heol": (Ipd, IpdParams),
    "heol-riachy": (Riachy, RiachyParams),
    "pd": (Pd, PdParams),
    "pid": (Pid, PidParams),
}
LAW_NAMES = tuple(LAWS)


def law_params_from_dict(law: str, data: Mapping[str, Any], base: Any = None,
                         prefix: str = "controller.") -> Any:
    """The parameter dataclass of `law` from a flat mapping (other laws' keys ignored)."""
    cls = LAWS[law][1]
    own = {k: v for k, v in data.items() if k in cls.__dataclass_fields__}
    choices = ({"gap_policy": GAP_POLICIES, "estimator": ESTIMATORS}
               if "gap_policy" in cls.__dataclass_fields__ else {})
    return dataclass_from_dict(base if base is not None else cls(), own, prefix, choices)


def make_law(law: str, params: Any, period_s: float, lag_s: float = 0.0) -> Law:
    """The strategy `law` with its parameters, for actuators with a first-order lag
    `lag_s` [s]; ConfigError names a bad parameter."""
    if law not in LAWS:
        raise ConfigError(f"law: {law!r} is not one of {', '.join(LAWS)}")
    cls, pcls = LAWS[law]
    if not isinstance(params, pcls):
        params = pcls(**{k: getattr(params, k) for k in pcls.__dataclass_fields__
                         if hasattr(params, k)})
    return cls(params, period_s, lag_s)
