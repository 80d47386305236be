"""The boat against the lines the user planned (issue 35, `heol-usv analyze`): each mission
of a bag (`mission`, nav_msgs/Path, odom metres or WGS-84 through `gnss/datum`) as its
lines (a lawnmower's pairs, else the legs between the waypoints), and per mission, while it
is in force: the cross-track off the lines over their middles (10 % cut at each end) while
the boat runs along one (within `NEAR_M` of it, heading within `ALONG_RAD` of its
direction), and the time outside the survey area (the lines' bounding box: a survey's
turns beyond the lines' ends are outside it, within the declared turn allowance) and how
far outside it the boat went.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from heol_usv_ros.contract.geodesy import Datum, enu_of_fix, fix_out_of_range
from heol_usv_ros.errors import BagError
from heol_usv_ros.mission.inputs import is_lawnmower, survey_lines
from heol_usv_ros.tools.metrics import RunLog

#: [m] a boat further than this from a line is not on it (a join, a turn)
NEAR_M = 2.5
#: [rad] a boat heading further than this from a line's direction is not running along it
ALONG_RAD = math.radians(20.0)
WGS84 = "wgs84"


@dataclass(frozen=True)
class PlannedMission:
    """A mission as the user sent it: from `t_s` [s, bag time], its lines [m, odom]."""

    t_s: float
    lines: tuple[tuple[complex, complex], ...]
    survey: bool  # a lawnmower (lines in pairs), else a route's legs


def lines_of(points: list[complex]) -> tuple[tuple[tuple[complex, complex], ...], bool]:
    """The planned lines of a mission's waypoints: a lawnmower's pairs, else its legs."""
    if is_lawnmower(points):
        return tuple(survey_lines(points)), True
    return tuple(zip(points, points[1:])), False


def planned_missions(bag: Path, namespace: str = "") -> list[PlannedMission]:
    """Every mission the bag holds for the vessel, in time order (an empty one, a hold,
    ends the one before it with no lines); BagError when a WGS-84 mission has no datum."""
    from heol_usv_ros.tools.bags import _open

    prefix = f"/{namespace.strip('/')}" if namespace.strip("/") else ""
    reader = _open(bag)
    try:
        wanted = {f"{prefix}/mission", f"{prefix}/gnss/datum"}
        conns = [c for c in reader.connections if c.topic in wanted]
        # (no connection: none read; rosbags reads every topic for an empty list)
        msgs = [(t * 1e-9, c.topic, reader.deserialize(raw, c.msgtype))
                for c, t, raw in reader.messages(connections=conns)] if conns else []
    finally:
        reader.close()
    datum: Datum | None = None
    out = []
    for t, topic, msg in sorted(msgs, key=lambda m: m[0]):
        if topic.endswith("/gnss/datum"):
            if fix_out_of_range(msg.latitude, msg.longitude, msg.altitude) is None:
                datum = Datum(msg.latitude, msg.longitude, msg.altitude)
            continue
        pts = [(p.pose.position.x, p.pose.position.y) for p in msg.poses]
        if not all(math.isfinite(a) and math.isfinite(b) for a, b in pts):
            continue  # refused by the trajectory node too
        if msg.header.frame_id == WGS84:
            if datum is None:
                raise BagError(f"{bag}: a WGS-84 mission at {t:.1f} s and no gnss/datum "
                               "before it")
            pts = [enu_of_fix(lat, lon, datum[2], datum)[:2] for lon, lat in pts]
        points = [complex(x, y) for x, y in pts]
        lines, survey = lines_of(points) if len(points) >= 2 else ((), False)
        out.append(PlannedMission(t, lines, survey))
    return out


def _bounding_box(lines) -> tuple[float, float, float, float]:
    pts = np.array([p for line in lines for p in line])
    return pts.real.min(), pts.real.max(), pts.imag.min(), pts.imag.max()


def cross_track_along(t: np.ndarray, position: np.ndarray, psi: np.ndarray, lines
                      ) -> np.ndarray:
    """|cross-track| [m] of each sample running along one of `lines` over its middle (NaN
    where on none)."""
    out = np.full(t.shape, np.nan)
    for a, b in lines:
        length = abs(b - a)
        if length <= 0.0:
            continue
        d = (b - a) / length
        w = (position - a) * d.conjugate()
        heading_off = np.abs(np.angle(np.exp(1j * psi) * d.conjugate()))
        on = ((w.real >= 0.1 * length) & (w.real <= 0.9 * length) & (np.abs(w.imag) < NEAR_M)
              & (heading_off < ALONG_RAD) & np.isnan(out))
        out[on] = np.abs(w.imag[on])
    return out


def mission_metrics(log: RunLog, missions: list[PlannedMission]) -> list[dict]:
    """Per mission with lines: its time span [s], the cross-track along its lines (RMS,
    max [m], samples) and the time outside the survey area [s]."""
    rows = []
    ends = [m.t_s for m in missions[1:]] + [math.inf]
    dt = np.diff(log.t, append=log.t[-1]) if log.t.size else log.t
    for k, (m, end) in enumerate(zip(missions, ends)):
        if not m.lines:
            continue
        sel = (log.t >= m.t_s) & (log.t < end) & np.isfinite(log.position)
        xte = cross_track_along(log.t[sel], log.position[sel], log.psi[sel], m.lines)
        on = np.isfinite(xte)
        x0, x1, y0, y1 = _bounding_box(m.lines)
        p = log.position[sel]
        beyond = np.maximum.reduce([x0 - p.real, p.real - x1, y0 - p.imag, p.imag - y1,
                                    np.zeros(p.shape)]) if p.size else np.zeros(0)
        outside = beyond > 0.0
        rows.append({
            "mission": k + 1, "kind": "survey" if m.survey else "route",
            "lines": len(m.lines), "t_start_s": m.t_s,
            "t_end_s": float(min(end, log.t[-1])) if log.t.size else m.t_s,
            "rms_cross_track_m": float(np.sqrt(np.mean(xte[on] ** 2))) if on.any()
            else math.nan,
            "max_cross_track_m": float(xte[on].max()) if on.any() else math.nan,
            "along_line_samples": int(on.sum()),
            "outside_area_s": float(np.sum(dt[sel][outside])),
            "max_outside_area_m": float(beyond.max()) if beyond.size else 0.0,
        })
    return rows
