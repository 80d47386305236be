"""Vessel parameters of the 3-DOF model (SPEC §2), reduced or physical."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .validation import ConfigError, choice, number, reject_unknown


@dataclass(frozen=True)
class VesselParams:
    """Coefficients of u̇ = F_u + a v r − β_u u, v̇ = b u r − β_v v, ṙ = Γ_r + c u v − γ r.

    a, b, c are dimensionless (c = (m_u − m_v)/I_r);
    beta_u, beta_v, gamma in 1/s. m_u, m_v [kg] and I_r [kg·m²] turn the normalized inputs
    into physical ones: τ_u = m_u F_u [N], τ_r = I_r Γ_r [N·m]. A vessel given by reduced
    parameters has m_u = m_v = I_r = 1.
    """

    a: float
    b: float
    c: float
    beta_u: float
    beta_v: float
    gamma: float
    m_u: float = 1.0
    m_v: float = 1.0
    I_r: float = 1.0

    @property
    def is_hovercraft(self) -> bool:
        return self.a == 1.0 and self.b == -1.0 and self.c == 0.0 and self.beta_u == self.beta_v


def hovercraft(beta: float, gamma: float) -> VesselParams:
    """The paper's hovercraft: a = 1, b = −1, c = 0, β_u = β_v = β."""
    return VesselParams(a=1.0, b=-1.0, c=0.0, beta_u=beta, beta_v=beta, gamma=gamma)


def from_physical(
    m: float, I_z: float, X_udot: float, Y_vdot: float, N_rdot: float,
    d_u: float, d_v: float, d_r: float,
) -> VesselParams:
    """Reduced coefficients from masses [kg], inertia [kg·m²], added masses (Fossen's sign:
    negative) and linear damping d_u, d_v [kg/s], d_r [kg·m²/s] (SPEC §2)."""
    m_u, m_v, I_r = m - X_udot, m - Y_vdot, I_z - N_rdot
    for name, value in (("m - X_udot", m_u), ("m - Y_vdot", m_v), ("I_z - N_rdot", I_r)):
        if not value > 0.0:
            raise ValueError(f"{name} must be positive, got {value}")
    a = m_v / m_u
    return VesselParams(
        a=a, b=-1.0 / a, c=(m_u - m_v) / I_r,
        beta_u=d_u / m_u, beta_v=d_v / m_v, gamma=d_r / I_r,
        m_u=m_u, m_v=m_v, I_r=I_r,
    )


_REDUCED = {"model", "a", "b", "c", "beta_u", "beta_v", "gamma"}
_PHYSICAL = {"model", "m", "I_z", "X_udot", "Y_vdot", "N_rdot", "d_u", "d_v", "d_r"}


def vessel_from_dict(data: Mapping[str, Any], prefix: str = "vessel.") -> VesselParams:
    """Parse `{model: reduced, a, b, c, beta_u, beta_v, gamma}` or
    `{model: physical, m, I_z, X_udot, Y_vdot, N_rdot, d_u, d_v, d_r}`."""
    model = choice(data, "model", ("reduced", "physical"), prefix, default="reduced")
    if model == "reduced":
        reject_unknown(data, _REDUCED, prefix)
        a = number(data, "a", prefix, lo=0.0, lo_open=True)
        return VesselParams(
            a=a,
            b=number(data, "b", prefix, default=-1.0 / a),
            c=number(data, "c", prefix, default=0.0),
            beta_u=number(data, "beta_u", prefix, lo=0.0),
            beta_v=number(data, "beta_v", prefix, lo=0.0),
            gamma=number(data, "gamma", prefix, lo=0.0),
        )
    reject_unknown(data, _PHYSICAL, prefix)
    values = {k: number(data, k, prefix) for k in ("m", "I_z")}
    for k in ("m", "I_z"):
        if values[k] <= 0.0:
            raise ConfigError(f"{prefix}{k}: must be positive, got {values[k]}")
    for k in ("X_udot", "Y_vdot", "N_rdot"):
        values[k] = number(data, k, prefix, default=0.0)
    for k in ("d_u", "d_v", "d_r"):
        values[k] = number(data, k, prefix, lo=0.0)
    try:
        return from_physical(**values)
    except ValueError as exc:
        raise ConfigError(f"{prefix}model: {exc}") from None
