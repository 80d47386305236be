"""What one guidance step returns (HEOL, its baselines and LOS alike)."""

from __future__ import annotations

from typing import NamedTuple


class GuidanceCommand(NamedTuple):
    """Outputs of one guidance step.

    F_u [m/s²] normalized surge force, tau_u [N] = m_u F_u, psi_ref [rad] heading setpoint
    (unwrapped), F_hat [m/s²] disturbance estimate (world, complex; 0 for laws without one),
    estimate_live: F_hat is an estimate (window full, or held across a short gap),
    w [m/s²] Brunovský input actually commanded, error [m] e = ζ* − ζ, saturated: τ_u was
    clipped, event: why the estimator window restarted, if it did, refused: why the sample
    was refused (then τ_u = 0 and ψ* is held), if it was, beyond_reach: ψ* was further from
    the heading than heading_reach_rad (the estimator was told what the edge gives),
    lead_clipped: the heading lead was held at its bound, fhat_held: F̂ was held at its
    last value (the heading further than hold_beyond_rad from ψ*, or within one estimator
    window of it), astern_withheld: τ_u was held at 0 instead of going astern, the reference
    being under way (astern_below_mps), not at the vessel's surge_force_min.

    A named tuple: built at every control step, and five times cheaper than a frozen
    dataclass (1.7 µs) there.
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
    estimate_live: bool = False
    refused: str | None = None
    beyond_reach: bool = False
    lead_clipped: bool = False
    fhat_held: bool = False
    astern_withheld: bool = False
