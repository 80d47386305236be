"""Tracking metrics of a run, from its time series (offline run or bag alike)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class RunLog:
    """Time series of one run, one row per control step.

    t [s]; position (true, not measured), reference [m], F_hat, disturbance [m/s²] as
    complex x + iy (world); missing samples are NaN;
    psi, psi_ref [rad]; tau_u [N], tau_r [N·m] commanded; thrust [N] (left, right) the
    thrust commands of a twin-thruster vessel (N × 2; None on other vessels).
    """

    t: np.ndarray
    position: np.ndarray
    reference: np.ndarray
    psi: np.ndarray
    psi_ref: np.ndarray
    tau_u: np.ndarray
    tau_r: np.ndarray
    F_hat: np.ndarray
    disturbance: np.ndarray
    thrust: np.ndarray | None = None

    @property
    def error(self) -> np.ndarray:
        """Position error ζ* − ζ [m], complex."""
        return self.reference - self.position


def tracking_metrics(log: RunLog, settle_after_s: float, scenario: str, controller: str) -> dict:
    """The fields of metrics.json: errors [m] over t >= settle_after_s, means over the last 10 s.

    `max_heading_error_rad` (largest |ψ* − ψ|) and `max_abs_fhat` [m/s²] over the same
    window show how close a run came to the bounds that follow from the declared limits
    (`heading_error_max`, the thrust authority; doc/tuning.md)."""
    err = np.abs(log.error)
    eps = 1e-9  # [s] stamps that went through integer nanoseconds
    settled = log.t >= settle_after_s - eps
    if not np.any(settled):
        raise ValueError(f"no sample at or after settle_after_s = {settle_after_s} s")
    last10 = log.t >= log.t[-1] - 10.0 - eps
    fhat = _nanmean(log.F_hat[last10])
    dist = _nanmean(log.disturbance[last10])
    return {
        "scenario": scenario,
        "controller": controller,
        "duration_s": float(log.t[-1] - log.t[0]),
        "samples": int(log.t.size),
        "settle_after_s": float(settle_after_s),
        "rms_error_m": float(np.sqrt(np.mean(err[settled] ** 2))),
        "max_error_m": float(err[settled].max()),
        "final_error_m": float(err[-1]),
        "fhat_mean_last10s": [float(fhat.real), float(fhat.imag)],
        "disturbance_mean_last10s": [float(dist.real), float(dist.imag)],
        "max_abs_tau_u": _nanmax_abs(log.tau_u),
        "max_abs_tau_r": _nanmax_abs(log.tau_r),
        "max_heading_error_rad": _nanmax_abs(wrapped(log.psi_ref[settled] - log.psi[settled])),
        "max_abs_fhat": _nanmax_abs(np.abs(log.F_hat[settled])),
    }


def json_safe(obj):
    """obj with NaN and infinities replaced by None (strict JSON)."""
    if isinstance(obj, float):
        return obj if np.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    return obj


def _nanmean(z: np.ndarray) -> complex:
    ok = np.isfinite(z)
    return complex(z[ok].mean()) if ok.any() else complex(np.nan, np.nan)


def wrapped(angles: np.ndarray) -> np.ndarray:
    """Angles [rad] mapped to (−π, π] elementwise (the differences of two headings)."""
    return np.angle(np.exp(1j * np.asarray(angles, dtype=float)))


def _nanmax_abs(x: np.ndarray) -> float:
    ok = np.isfinite(x)
    return float(np.abs(x[ok]).max()) if ok.any() else float("nan")


def cross_track_errors(position: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Distance [m] from each position to the polyline `path` (complex arrays, world).

    The nearest vertex comes from a k-d tree; the distance is then the exact one to the
    two segments that meet there, so a 1.5 cm vertex spacing costs no resolution.
    """
    from scipy.spatial import cKDTree

    path = path[np.isfinite(path)]
    pos = position[np.isfinite(position)]
    pts = np.column_stack([path.real, path.imag])
    _, k = cKDTree(pts).query(np.column_stack([pos.real, pos.imag]))
    best = np.abs(pos - path[k])
    for lo in (k - 1, k):
        lo = np.clip(lo, 0, path.size - 2)
        a, b = path[lo], path[lo + 1]
        seg = b - a
        length2 = np.maximum(np.abs(seg) ** 2, 1e-18)
        s = np.clip(((pos - a) * seg.conjugate()).real / length2, 0.0, 1.0)
        best = np.minimum(best, np.abs(pos - (a + s * seg)))
    return best


def effort_metrics(log: RunLog, settle_after_s: float, thrust_limits: tuple[float, float]
                   | None = None, yaw_moment_max: float = np.inf,
                   surge_limits: tuple[float, float] = (-np.inf, np.inf),
                   heading_error_max: float = np.inf) -> dict:
    """∫τ_u² dt [N²·s], ∫τ_r² dt [N²·m²·s] and the time at a limit, over t >= settle_after_s.

    A limit is what the nodes' /diagnostics report as one: a propeller thrust at its limit
    (twin-thruster vessel, the allocator), the surge force or the yaw moment commanded at
    its declared limit (guidance, autopilot), or the heading error beyond heading_error_max
    [rad] (autopilot: the error at which the yaw moment limit is reached, so the yaw
    authority holds the turn). `limit_share` (0..1) is the share of the window with any of
    them, `time_at_limit_s` [s] that time; `actuator_limit_share` counts the actuator
    outputs alone (thrusts on a twin-thruster vessel, else the wrench) and
    `yaw_limit_share` the yaw authority (moment or heading error)."""
    eps = 1e-9
    sel = log.t >= settle_after_s - eps
    dt = float(np.median(np.diff(log.t))) if log.t.size > 1 else 0.0
    tau_u, tau_r = np.nan_to_num(log.tau_u[sel]), np.nan_to_num(log.tau_r[sel])
    surge = (tau_u <= surge_limits[0] + eps) | (tau_u >= surge_limits[1] - eps)
    yaw = np.abs(tau_r) >= yaw_moment_max - eps
    if thrust_limits is not None and log.thrust is not None:
        lo, hi = thrust_limits
        th = log.thrust[sel]
        actuators = np.any((th <= lo + eps) | (th >= hi - eps), axis=1)
    else:
        actuators = surge | yaw
    heading = np.abs(np.angle(np.exp(1j * (log.psi_ref[sel] - log.psi[sel])))) > heading_error_max
    yaw_authority = yaw | heading
    at_limit = actuators | surge | yaw_authority

    def share(mask: np.ndarray) -> float:
        return float(np.mean(mask)) if mask.size else 0.0

    return {"effort_tau_u": float(np.sum(tau_u**2) * dt),
            "effort_tau_r": float(np.sum(tau_r**2) * dt),
            "time_at_limit_s": float(np.sum(at_limit) * dt),
            "limit_share": share(at_limit),
            "actuator_limit_share": share(actuators),
            "yaw_limit_share": share(yaw_authority)}
