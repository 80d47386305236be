"""`heol-usv replay`: recorded odometry and reference through the guidance and autopilot core.

For each odometry sample of the bag (in the order recorded, repeated stamps skipped as the
nodes skip them) the core computes τ_u*, ψ*, τ_r; these are compared with the commands
recorded at the same stamp. With the parameters of the run the difference is zero to
rounding (a regression check of a new controller version against sea-trial logs); with
other parameters it shows how the commands would have differed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from heol_usv_ros.control.autopilot import (
    AutopilotParams,
    HeadingAutopilot,
    autopilot_params_from_dict,
)
from heol_usv_ros.control.controller import controller_from_dict, controller_keys
from heol_usv_ros.control.samples import OdometrySample
from heol_usv_ros.control.vessel_controller import VesselController
from heol_usv_ros.tools.bags import BagError, read_samples
from heol_usv_ros.tools.metrics import wrapped
from heol_usv_ros.validation import ConfigError


def node_params(params_file: Path, node: str, namespace: str = "") -> dict[str, Any]:
    """The ros__parameters a node `/<namespace>/<node>` gets from a ROS 2 params file.

    Sections `/**`, `/**/<node>`, `<node>`, `/<ns>/<node>` and `<ns>/<node>` apply, the
    more specific later (rcl's precedence for one file).
    """
    try:
        data = yaml.safe_load(Path(params_file).read_text()) or {}
    except OSError as exc:
        raise ConfigError(f"{params_file}: cannot read params file ({exc.strerror})") from None
    except yaml.YAMLError:
        raise ConfigError(f"{params_file}: malformed YAML") from None
    if not isinstance(data, Mapping):
        raise ConfigError(f"{params_file}: expected a mapping of node names")
    ns = namespace.strip("/")
    full = f"/{ns}/{node}" if ns else f"/{node}"
    keys = ["/**", f"/**/{node}", node, full.lstrip("/"), full]
    out: dict[str, Any] = {}
    for key in keys:
        section = data.get(key)
        if isinstance(section, Mapping):
            out.update(section.get("ros__parameters") or {})
    return out


def _core_params(values: Mapping[str, Any], cls=None) -> dict[str, Any]:
    """The core's keys of a node's parameters (those of `cls`, else of any guidance law)."""
    names = {f.name for f in fields(cls)} if cls is not None else controller_keys()
    return {k: v for k, v in values.items() if k in names}


@dataclass
class ReplayResult:
    samples: int
    compared: int
    max_abs: dict[str, float]  # largest |replayed − recorded| per command
    max_rel: dict[str, float]  # the same, relative to the largest recorded magnitude
    t_worst: dict[str, float]

    def as_dict(self) -> dict[str, Any]:
        return {"samples": self.samples, "compared": self.compared, "max_abs": self.max_abs,
                "max_rel": self.max_rel, "t_of_max": self.t_worst}


def replay(bag: Path, params_file: Path, namespace: str = "") -> ReplayResult:
    """Replay the bag's odometry through the core with the parameters of `params_file`."""
    g_values = node_params(params_file, "guidance", namespace)
    a_values = node_params(params_file, "autopilot", namespace)
    controller = controller_from_dict(_core_params(g_values), prefix="guidance.")
    ap = autopilot_params_from_dict(_core_params(a_values, AutopilotParams),
                                    prefix="autopilot.")
    data = read_samples(bag, namespace)
    if data.reference is None:
        raise BagError(f"{bag}: reference/trajectory has no message")
    vessel = VesselController(controller.make(), HeadingAutopilot(ap))
    ref = data.reference.sample
    seen: set[int] = set()
    rows = []
    for ns, state in zip(data.odom.stamps.tolist(), data.odom.values.tolist()):
        if ns in seen:
            continue
        seen.add(ns)
        out = vessel.step(OdometrySample(ns / 1e9, *state), ref)
        rows.append((ns, out.guidance.tau_u, out.guidance.psi_ref, out.tau_r))
    recorded = {"tau_u": (data.surge, 0), "psi_ref": (data.heading, 0), "tau_r": (data.yaw, 1)}
    max_abs, max_rel, t_worst = {}, {}, {}
    compared = 0
    stamps = np.array([row[0] for row in rows], dtype=np.int64)
    for i, key in enumerate(("tau_u", "psi_ref", "tau_r"), start=1):
        series, col = recorded[key]
        # The command computed from each odometry sample: the first with its stamp.
        rec = series.at(stamps, col)
        mine = np.array([row[i] for row in rows])
        ok = np.isfinite(rec)
        d = np.abs(mine - rec)
        if key == "psi_ref":
            d = np.abs(wrapped(mine - rec))
        count = int(ok.sum())
        compared = max(compared, count)
        if count:
            k = int(np.argmax(np.where(ok, d, -1.0)))
            scale = float(np.abs(rec[ok]).max())
            max_abs[key] = float(d[k])
            max_rel[key] = float(d[k]) / scale if scale > 0 else float(d[k])
            t_worst[key] = stamps[k] / 1e9
        else:
            max_abs[key] = max_rel[key] = t_worst[key] = math.nan
    if compared == 0:
        raise BagError(f"{bag}: no recorded command shares a stamp with the odometry")
    return ReplayResult(len(rows), compared, max_abs, max_rel, t_worst)
