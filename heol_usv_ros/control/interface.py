"""The guidance interface: what HEOL (`FlatnessGuidance` with any law) and line of sight
(`LosGuidance`) both offer, so that the vessel controller, the replay and the guidance node
drive either without asking what it is."""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol

from heol_usv_ros.control.command import GuidanceCommand


class EstimateCounts(NamedTuple):
    """How the disturbance estimate is doing, for health reports: `estimates` (the law
    has an estimate of F at all), window `restarts` and samples where F̂ was `bounded`
    at fhat_max, both counted since the guidance was built."""

    estimates: bool
    restarts: int
    bounded: int


class Guidance(Protocol):
    """One guidance law for one vessel: reference and state in, (τ_u*, ψ*) out."""

    params: Any

    @property
    def odom_latency_s(self) -> float:
        """The odometry latency the guidance compensates [s] (0: none)."""

    def reference_time(self, t: float) -> float:
        """When the command computed from the sample stamped t [s] acts: where the
        reference is evaluated for it."""

    def set_reference(self, reference: Any, t_start: float, t_end: float) -> None:
        """A new reference (anything with `sample(t)`), valid over [t_start, t_end] [s]."""

    def reset(self) -> None:
        """Forget the past (estimator window, integrals, held heading)."""

    def step(self, t: float, x: float, y: float, psi: float, u: float, v: float,
             ref_position: complex, ref_velocity: complex, ref_acceleration: complex,
             r: float = 0.0) -> GuidanceCommand:
        """One control step from the odometry sample stamped t (see OdometrySample) with
        the reference at `reference_time(t)`."""

    def estimate_counts(self) -> EstimateCounts: ...

    def diagnostics(self) -> dict[str, str]:
        """Counters for /diagnostics."""

    def describe(self) -> str:
        """One line for the log: the law and its tunables."""
