"""The part of F̂ fixed in the hull, and the estimator's lag on it as the vessel turns.

Much of what F carries turns with the hull: a mass or a damping the vessel was told wrong
(told half the mass, F̂ carries half the thrust the cruise takes), the hull's own drag
beside the model's β. Written F ≈ F_w + e^{iψ} F_b (F_w fixed in the world: current, mean
wind; F_b fixed in the hull), F̂ is a window's average: for F linear in time it is exact
at the window's middle (the velocity estimator's least-squares slope and SPEC's kernel
alike), so it lags F by T/2. While the vessel turns at ψ̇, the hull-fixed part moves by
i ψ̇ e^{iψ} F_b per second: a force across the track of |F_b| ψ̇ T/2, which the position
loop answers with an error |F_b| ψ̇ T / (2 K_p) (told m_u × 0.5 on S3: about 2 cm).

F_b is fitted, not modelled: an exponentially weighted least-squares fit of F̂ on
(1, e^{iψ}) over a time far longer than a turn, used only once the headings in it are
spread enough to tell the hull from the world (a straight run cannot).
"""

from __future__ import annotations

import math

from heol_usv_ros.control.flatness import heading_rate_of

#: Below this reference speed [m/s] the course has no rate (holding a point).
COURSE_SPEED_MIN = 0.1


def course_rate(ref_velocity: complex, ref_acceleration: complex) -> float:
    """ψ̇_c = Im(conj(ζ̇*) ζ̈*) / |ζ̇*|² [rad/s], `heading_rate_of` the reference velocity:
    the rate at which the reference's course turns, world frame (0 below
    COURSE_SPEED_MIN). The reference's, not the measured yaw rate: that one carries the
    heading loop's own oscillation, and a lead built on it feeds the loop
    (measured: told m_u × 0.5 on the full Otter, 3.69 cm against 2.87)."""
    if abs(ref_velocity) < COURSE_SPEED_MIN:
        return 0.0
    return heading_rate_of(ref_velocity, ref_acceleration)


class HullFixedPart:
    """Weighted least-squares fit F̂ ≈ F_w + e^{iψ} F_b over the last `fit_s` seconds
    (exponential forgetting); `F_b` [m/s², hull frame as a complex x_b + i y_b]."""

    #: The spread of headings the fit needs: 1 − |mean of e^{iψ}|² (0: one heading all
    #: along, 1: headings all round); below it F_b is held.
    SPREAD_MIN = 0.5

    def __init__(self, fit_s: float):
        if not (fit_s > 0.0 and math.isfinite(fit_s)):
            raise ValueError(f"fit time must be a positive number of seconds, got {fit_s}")
        self.fit_s = float(fit_s)
        self.reset()

    def reset(self) -> None:
        """Forget the fit: F_b = 0 until headings are spread again."""
        self._n = 0
        self._z = self._F = self._zF = 0j
        self._dt = self._forget = 0.0
        self.F_b = 0j
        #: 1 − |mean of e^{iψ}|² over the fit's memory (0: one heading, 1: all round)
        self.spread = 0.0
        #: F_b has been fitted (the headings were spread enough at least once since reset)
        self.fitted = False

    def update(self, dt: float, heading: complex, F_hat: complex) -> complex:
        """Add the estimate F̂ [m/s²] at the heading e^{iψ} (a unit complex), dt [s] after
        the previous one; returns F_b."""
        if dt != self._dt:  # once per period: the forgetting of a step that long
            self._dt, self._forget = dt, 1.0 - math.exp(-dt / self.fit_s)
        a = self._forget
        if self._n * a < 1.0:
            # A plain mean until the fit has seen fit_s worth of samples, then forgetting.
            self._n += 1
            a = max(a, 1.0 / self._n)
        z = self._z = self._z + a * (heading - self._z)
        F = self._F = self._F + a * (F_hat - self._F)
        zF = self._zF = self._zF + a * (heading.conjugate() * F_hat - self._zF)
        spread = self.spread = 1.0 - abs(z) ** 2
        if spread > self.SPREAD_MIN:
            self.F_b = (zF - z.conjugate() * F) / spread
            self.fitted = True
        return self.F_b

    def diagnostics(self) -> dict[str, str]:
        """What the fit carries, for /diagnostics: whether F_b is fitted, the spread of
        headings it rests on and |F_b| [m/s²] (a large one: a mass or drag told wrong)."""
        state = ("fitted" if self.fitted else
                 f"waiting for headings spread over {self.SPREAD_MIN:g} (a straight run "
                 "cannot tell the hull from the world)")
        return {"hull_fit": state, "hull_fit_heading_spread": f"{self.spread:.2f}",
                "hull_fixed_part_m_s2": f"{abs(self.F_b):.3f}"}


def hull_lead(F_b: complex, heading: complex, turn_rate: float, lag_s: float,
              lag_across_s: float | None = None) -> complex:
    """i ψ̇ e^{iψ} F_b × lag [m/s²]: how far the hull-fixed part of F has moved, world
    frame, in the lag_s [s] by which F̂ lags F, the vessel turning at ψ̇ [rad/s]. F̂'s
    component across the heading may lag by lag_across_s of its own (its own window):
    the move along the heading, −ψ̇ Im F_b, is then carried over lag_s, the one across,
    ψ̇ Re F_b, over lag_across_s."""
    if lag_across_s is None or lag_across_s == lag_s:
        return 1j * turn_rate * lag_s * heading * F_b
    return heading * turn_rate * complex(-F_b.imag * lag_s, F_b.real * lag_across_s)
