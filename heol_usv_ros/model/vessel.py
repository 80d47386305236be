"""Vessel parameters of the 3-DOF model (SPEC §2), reduced or physical."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

from heol_usv_ros.model.thrusters import TwinThrusters
from heol_usv_ros.validation import ConfigError, choice, number, reject_unknown

KNOT = 0.5144  # [m/s]


@dataclass(frozen=True)
class VesselParams:
    """Coefficients of u̇ = F_u + a v r − β_u u, v̇ = b u r − β_v v, ṙ = Γ_r + c u v − γ r.

    a, b, c are dimensionless (c = (m_u − m_v)/I_r);
    beta_u, beta_v, gamma in 1/s. m_u, m_v [kg] and I_r [kg·m²] turn the normalized inputs
    into physical ones: τ_u = m_u F_u [N], τ_r = I_r Γ_r [N·m]. A vessel given by reduced
    parameters has m_u = m_v = I_r = 1. gamma_rr [1/rad] adds the nonlinear yaw damping
    −γ_rr |r| r to ṙ (0 in the paper's model). thrusters: the twin propellers, when the
    vessel is driven through them (None: the wrench is applied directly).

    For the simulated plant only: `dynamics` "3dof" integrates these equations,
    "otter_6dof" Fossen's full Otter (`sim_node.otter_full`; these coefficients are then
    its diagonal reduction); `driver` says how a thruster vessel turns a wrench command
    into propeller speeds: "yaw_first" (`thrusters.allocate`, as the allocator node) or
    "plain" (otter.py's allocation: no yaw priority, one thrust curve both ways).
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
    gamma_rr: float = 0.0
    thrusters: TwinThrusters | None = None
    dynamics: str = "3dof"
    driver: str = "yaw_first"
    payload_kg: float = 0.0  # the Otter's payload [kg] (the full Otter's CG and mass)
    #: the centre of gravity's distance ahead of base_link [m]: 0 where the equations above
    #: hold at base_link (the 3-DOF models), x_g for Fossen's full Otter (its couplings
    #: m x_g push base_link sideways under a yaw moment)
    cg_x_m: float = 0.0

    @property
    def through_allocator(self) -> bool:
        """Whether the vessel is commanded in thrusts made by the allocator (yaw first);
        otherwise it takes the wrench (no thrusters, or its own plain driver)."""
        return self.thrusters is not None and self.driver == "yaw_first"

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


OTTER_HULL_CG_M = (0.2, 0.0, -0.2)  # the hull's CG from CO [m] (otter.py)
OTTER_PAYLOAD_AT_M = (0.05, 0.0, -0.35)  # where otter.py puts the payload [m]


def otter_cg(payload_kg: float, m_hull: float = 55.0) -> list[float]:
    """r_g [m]: the Otter's centre of gravity from CO with its payload (otter.py's
    r_g = (m r_hull + m_p r_p) / (m + m_p))."""
    return [(m_hull * a + payload_kg * b) / (m_hull + payload_kg)
            for a, b in zip(OTTER_HULL_CG_M, OTTER_PAYLOAD_AT_M)]


def otter_cg_x(payload_kg: float) -> float:
    """x_g [m]: how far the Otter's CG sits ahead of CO (0.153 m with 25 kg)."""
    return otter_cg(payload_kg)[0]


def otter_fossen(payload_kg: float = 25.0) -> VesselParams:
    """Fossen's Otter USV (MSS toolbox, `otter.py`) reduced to the diagonal 3-DOF model.

    Hull 55 kg with the payload at (0.05, 0, −0.35) m, L = 2 m; added masses
    X_u̇ = −0.1 m, Y_v̇ = −1.5 m, N_ṙ = −1.7 I_z (m = hull mass, as Fossen); surge damping
    from the top speed (the 2 × 119.7 N bollard thrust balances it at 6 knots), sway and yaw
    time constants 1 s, nonlinear yaw damping 10 d_r |r| r; propellers at ±0.395 m.
    Left out (SPEC §2's model has a diagonal mass matrix): the CG offset couplings m x_g
    and Fossen's cross-flow drag.
    """
    if not (0.0 <= payload_kg <= 45.0):
        raise ValueError(f"payload_kg: the Otter carries 0 to 45 kg, got {payload_kg}")
    m_hull, L = 55.0, 2.0
    r_pay = OTTER_PAYLOAD_AT_M
    m = m_hull + payload_kg
    r_g = otter_cg(payload_kg, m_hull)
    # Fossen: Ig = m_hull R66² − m_hull S(r_g)² − m_p S(r_p)² (z-z entry), then MRB at CO.
    I_g = (m_hull * (0.25 * L) ** 2 + m_hull * (r_g[0] ** 2 + r_g[1] ** 2)
           + payload_kg * (r_pay[0] ** 2 + r_pay[1] ** 2))
    I_z = I_g + m * (r_g[0] ** 2 + r_g[1] ** 2)
    X_udot, Y_vdot, N_rdot = -0.1 * m_hull, -1.5 * m_hull, -1.7 * I_g
    thrusters = TwinThrusters()
    d_u = 2.0 * thrusters.thrust_max_n / (6.0 * KNOT)
    m_v, I_r = m - Y_vdot, I_z - N_rdot
    vessel = from_physical(m, I_z, X_udot, Y_vdot, N_rdot, d_u=d_u, d_v=m_v / 1.0,
                           d_r=I_r / 1.0)
    return replace(vessel, gamma_rr=10.0 * vessel.gamma, thrusters=thrusters,
                   payload_kg=payload_kg)


MODELS = ("reduced", "physical", "otter_fossen", "otter_fossen_6dof")
DRIVERS = ("yaw_first", "plain")
_REDUCED = {"model", "a", "b", "c", "beta_u", "beta_v", "gamma"}
_PHYSICAL = {"model", "m", "I_z", "X_udot", "Y_vdot", "N_rdot", "d_u", "d_v", "d_r"}


def vessel_from_dict(data: Mapping[str, Any], prefix: str = "vessel.") -> VesselParams:
    """Parse `{model: reduced, a, b, c, beta_u, beta_v, gamma}`,
    `{model: physical, m, I_z, X_udot, Y_vdot, N_rdot, d_u, d_v, d_r}` or
    `{model: otter_fossen | otter_fossen_6dof, payload_kg, driver: yaw_first | plain}`."""
    model = choice(data, "model", MODELS, prefix, default="reduced")
    if model in ("otter_fossen", "otter_fossen_6dof"):
        reject_unknown(data, {"model", "payload_kg", "driver"}, prefix)
        payload = number(data, "payload_kg", prefix, default=25.0, lo=0.0, hi=45.0)
        driver = choice(data, "driver", DRIVERS, prefix, default="yaw_first")
        full = model == "otter_fossen_6dof"
        return replace(otter_fossen(payload), dynamics="otter_6dof" if full else "3dof",
                       driver=driver, payload_kg=payload,
                       cg_x_m=otter_cg_x(payload) if full else 0.0)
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
