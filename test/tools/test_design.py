"""Crossed campaign designs (issue 39): a scrambled Sobol or Latin hypercube sample over
every axis at once. Checked against what such a sample is: each axis's values one per
stratum (Sobol at a power of 2, any Latin hypercube), log-uniform scale factors, polar
norms and directions inside their ranges, choices in equal shares; the same seed the same
design; a small crossed sweep summarised as a whole."""

from __future__ import annotations

import math

import numpy as np
import pytest

from heol_usv_ros.tools.sweep import campaign_from_dict, cases, sweep
from heol_usv_ros.validation import ConfigError

AXES = {"controller.m_u": {"scale_range": [0.5, 2.0]},
        "controller.cg_x_m": {"range": [-0.2, 0.2]},
        "disturbances.current": {"norm_range": [0.0, 0.4],
                                          "toward_range_deg": [0.0, 360.0]},
        "vessel.model": {"choice": ["otter_3dof", "otter_fossen_6dof"]}}


def _campaign(design="sobol", points=64, seed=7, **more):
    return campaign_from_dict({"name": "x", "scenarios": ["s3_otter_figure8"],
                               "controllers": ["heol", "flatness-pid"], "seeds": [31, 32],
                               "design": design, "points": points, "design_seed": seed,
                               "axes": AXES, **more})


def _one_per_stratum(u: np.ndarray) -> bool:
    n = u.size
    return sorted(np.floor(u * n).astype(int).tolist()) == list(range(n))


@pytest.mark.parametrize("design", ["sobol", "latin_hypercube"])
def test_every_axis_is_spread_one_point_per_stratum(design):
    c = _campaign(design)
    by = {a.key: a for a in c.axes}
    assert all(len(a.values) == 64 for a in c.axes)
    scale = np.array(by["controller.m_u"].values)
    assert by["controller.m_u"].scale and scale.min() >= 0.5 and scale.max() <= 2.0
    # log-uniform: x 0.5 as likely as x 2; log2(factor) + 1 over [0, 2) one per stratum
    assert _one_per_stratum((np.log2(scale) + 1.0) / 2.0 - 1e-12)
    cg = np.array(by["controller.cg_x_m"].values)
    assert _one_per_stratum((cg + 0.2) / 0.4 - 1e-12)
    vec = np.array(by["disturbances.current"].values)
    norm = np.hypot(vec[:, 0], vec[:, 1])
    assert norm.max() <= 0.4 + 1e-9 and _one_per_stratum(norm / 0.4 - 1e-9)
    toward = np.degrees(np.arctan2(vec[:, 1], vec[:, 0])) % 360.0
    assert norm.min() > 1e-6 and _one_per_stratum(toward / 360.0 - 1e-9)
    models = by["vessel.model"].values
    assert models.count("otter_3dof") == models.count("otter_fossen_6dof") == 32
    # Every point a case at every seed and controller.
    assert len(cases(c)) == 64 * 2 * 2


def test_the_same_seed_gives_the_same_design_and_another_seed_another():
    a, b, other = _campaign(), _campaign(), _campaign(seed=8)
    assert [x.values for x in a.axes] == [x.values for x in b.axes]
    assert [x.values for x in a.axes] != [x.values for x in other.axes]


def test_a_malformed_crossed_design_is_refused_in_one_line():
    with pytest.raises(ConfigError, match="power of 2, got 100 \\(try 128 or 256\\)"):
        _campaign(points=100)
    with pytest.raises(ConfigError, match="a crossed design's axis is"):
        campaign_from_dict({"scenarios": ["s1_hovercraft_line"], "design": "sobol",
                            "points": 4, "axes": {"controller.m_u": [1.0, 2.0]}})
    with pytest.raises(ConfigError, match="points: a crossed design"):
        campaign_from_dict({"scenarios": ["s1_hovercraft_line"], "points": 4,
                            "axes": {"controller.m_u": [1.0]}})
    with pytest.raises(ConfigError, match="scale_range: expected factors > 0"):
        campaign_from_dict({"scenarios": ["s1_hovercraft_line"], "design": "sobol",
                            "points": 4, "axes": {"controller.m_u": {"scale_range": [0, 2]}}})


def test_a_crossed_sweep_is_summarised_as_a_whole(tmp_path):
    c = campaign_from_dict({
        "name": "small", "scenarios": ["s1_hovercraft_line"],
        "controllers": ["heol", "flatness-pid"], "seeds": [1],
        "set": {"duration_s": 6.0, "settle_after_s": 2.0},
        "design": "latin_hypercube", "points": 3, "design_seed": 1,
        "axes": {"controller.m_u": {"scale_range": [0.7, 1.4]},
                 "disturbances.noise.velocity_std": {"range": [0.0, 0.02]}},
        "metrics": ["rms_error_m"], "thresholds": {"rms_error_m": 0.05}})
    rows = sweep(c, tmp_path / "out", workers=1, progress=False)
    assert len(rows) == 6 and all(r["status"] == "ok" for r in rows)
    text = (tmp_path / "out" / "summary.md").read_text()
    assert "Crossed design (latin_hypercube): 3 points over 2 axes" in text
    heol = [r["rms_error_m"] for r in rows if r["controller"] == "heol"]
    assert f"| heol | {np.median(heol):.4g} | {max(heol):.4g} |" in text
    pid = [r["rms_error_m"] for r in rows if r["controller"] == "flatness-pid"]
    ratio = np.median(pid) / np.median(heol)
    assert f"median flatness-pid / median HEOL = {ratio:.2f}" in text
    assert "## rms_error_m against" not in text  # no per-level tables of 3 levels each
    assert (tmp_path / "out" / "crossed.png").read_bytes()[:4] == b"\x89PNG"
    assert math.isfinite(ratio)
