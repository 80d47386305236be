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
    """The fields of metrics.json: errors [m] over t >= settle_after_s, means over the last 10 s."""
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


def _nanmax_abs(x: np.ndarray) -> float:
    ok = np.isfinite(x)
    return float(np.abs(x[ok]).max()) if ok.any() else float("nan")
