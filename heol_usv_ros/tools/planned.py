"""The boat against the lines the user planned (issue 35, `heol-usv analyze`): each mission
of a bag (`mission`, nav_msgs/Path, odom metres or WGS-84 through `gnss/datum`) as its
lines (a lawnmower's pairs, else the legs between the waypoints), and per mission, while it
is in force: the cross-track off the lines over their middles (10 % cut at each end) while
the boat runs along one (within `NEAR_M` of it, its course over ground within `ALONG_RAD`
of the line's direction: a boat crabbing into a cross current or wind is on its line), the
time outside the survey area (the lines' bounding box: a survey's turns beyond the lines'
ends are outside it, within the declared turn allowance) and how far outside it the boat
went; each mission's join (its start to the first sample along a line) with its surge
force, and each restart's join (a pause's end, a re-plan: from the trajectory node's
/diagnostics).
`mission_figures` draws them, one figure per mission.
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
#: [rad] a boat whose course is further than this from a line's direction is not running
#: along it
ALONG_RAD = math.radians(20.0)
#: [s] the span the course over ground is taken over; [m/s] slower than this, no course
COURSE_SPAN_S = 1.0
COURSE_MIN_SPEED = 0.1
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


def restarts_of(bag: Path, namespace: str = "") -> list[tuple[float, str]]:
    """(bag time [s], "resume" or "re-plan") of each time the vessel's mission started
    again from where the boat was, read from the trajectory node's /diagnostics reports: a
    resume is the first report in state running after one in state paused, a re-plan one
    whose `replans` count went up within a mission (the boat held back: mission_replan_m).
    The reports come once a second: each is placed up to 1 s late."""
    from heol_usv_ros.tools.bags import _open

    name = f"/{namespace.strip('/')}/trajectory" if namespace.strip("/") else "/trajectory"
    reader = _open(bag)
    try:
        conns = [c for c in reader.connections if c.topic == "/diagnostics"]
        reports = []
        for c, t, raw in (reader.messages(connections=conns) if conns else ()):
            for st in reader.deserialize(raw, c.msgtype).status:
                if st.name == name:
                    values = {kv.key: kv.value for kv in st.values}
                    if "state" in values:
                        reports.append((t * 1e-9, values))
    finally:
        reader.close()
    reports.sort(key=lambda r: r[0])
    out = []
    for (_, before), (t, now) in zip(reports, reports[1:]):
        if before["state"] == "paused" and now["state"] == "running":
            out.append((t, "resume"))
        elif (before.get("mission") == now.get("mission") and "replans" in now
              and int(now["replans"]) > int(before.get("replans", "0"))):
            out.append((t, "re-plan"))
    return out


def lines_text(n: int) -> str:
    """'1 line', '4 lines'."""
    return f"{n} line" if n == 1 else f"{n} lines"


def _bounding_box(lines) -> tuple[float, float, float, float]:
    pts = np.array([p for line in lines for p in line])
    return pts.real.min(), pts.real.max(), pts.imag.min(), pts.imag.max()


def course_over_ground(t: np.ndarray, position: np.ndarray,
                       span_s: float = COURSE_SPAN_S) -> np.ndarray:
    """Direction of travel [rad, ENU] over `span_s` centred on each sample (NaN where the
    boat moves slower than COURSE_MIN_SPEED): not the heading, which a cross current or
    wind turns away from the course by the crab angle."""
    if t.size < 2:
        return np.full(t.shape, np.nan)

    def at(ts):
        return np.interp(ts, t, position.real) + 1j * np.interp(ts, t, position.imag)

    lo, hi = np.maximum(t - span_s / 2, t[0]), np.minimum(t + span_s / 2, t[-1])
    d = at(hi) - at(lo)
    span = hi - lo
    fast = (span > 0) & (np.abs(d) > COURSE_MIN_SPEED * np.where(span > 0, span, 1.0))
    return np.where(fast, np.angle(d), np.nan)


def cross_track_along(t: np.ndarray, position: np.ndarray, lines) -> np.ndarray:
    """|cross-track| [m] of each sample running along one of `lines` over its middle (NaN
    where on none): within NEAR_M of it, its course within ALONG_RAD of the line's."""
    out = np.full(t.shape, np.nan)
    course = course_over_ground(t, position)
    for a, b in lines:
        length = abs(b - a)
        if length <= 0.0:
            continue
        d = (b - a) / length
        w = (position - a) * d.conjugate()
        course_off = np.abs(np.angle(np.exp(1j * course) * d.conjugate()))
        with np.errstate(invalid="ignore"):
            on = ((w.real >= 0.1 * length) & (w.real <= 0.9 * length)
                  & (np.abs(w.imag) < NEAR_M) & (course_off < ALONG_RAD) & np.isnan(out))
        out[on] = np.abs(w.imag[on])
    return out


def _join(t: np.ndarray, tau_u: np.ndarray, on: np.ndarray) -> dict:
    """The join: from the mission's start to the first sample along one of its lines (the
    whole mission when the boat never got on one): its length [s] and surge force [N]."""
    if not t.size:
        return {"join_s": 0.0, "join_max_tau_u": math.nan, "join_min_tau_u": math.nan}
    first = int(np.argmax(on)) if on.any() else t.size
    end = t[first] if first < t.size else t[-1]
    tau = tau_u[:first][np.isfinite(tau_u[:first])]
    return {"join_s": float(end - t[0]),
            "join_max_tau_u": float(tau.max()) if tau.size else math.nan,
            "join_min_tau_u": float(tau.min()) if tau.size else math.nan}


def mission_metrics(log: RunLog, missions: list[PlannedMission],
                    restarts: list[tuple[float, str]] = ()) -> list[dict]:
    """Per mission with lines: its time span [s], the cross-track along its lines (RMS,
    max [m], samples), the time outside the survey area [s], its join (`_join`) and the
    join of each restart in its span (`restarts_of`: a resume, a re-plan; from it to the
    first sample back on a line, as a join)."""
    rows = []
    ends = [m.t_s for m in missions[1:]] + [math.inf]
    dt = np.diff(log.t, append=log.t[-1]) if log.t.size else log.t
    for k, (m, end) in enumerate(zip(missions, ends)):
        if not m.lines:
            continue
        sel = (log.t >= m.t_s) & (log.t < end) & np.isfinite(log.position)
        xte = cross_track_along(log.t[sel], log.position[sel], m.lines)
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
            **_join(log.t[sel], log.tau_u[sel], on),
            "restarts": [{"t_s": t_r, "kind": kind,
                          **_join(log.t[sel][after], log.tau_u[sel][after], on[after])}
                         for t_r, kind in restarts if m.t_s <= t_r < end
                         for after in [log.t[sel] >= t_r]],
        })
    return rows


def mission_figures(log: RunLog, missions: list[PlannedMission], rows: list[dict],
                    out: Path) -> list[Path]:
    """mission_<k>.png per row of `mission_metrics`: the plan (planned lines, survey area,
    reference and boat while the mission is in force, the join in its own colour), the
    cross-track along the lines and the surge force over time, the join shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for row in rows:
        m = missions[row["mission"] - 1]
        sel = (log.t >= row["t_start_s"]) & (log.t <= row["t_end_s"])
        t, p, ref = log.t[sel], log.position[sel], log.reference[sel]
        joined = t <= t[0] + row["join_s"] if t.size else t.astype(bool)
        fig = plt.figure(figsize=(11, 5.5))
        plan = fig.add_subplot(1, 2, 1)
        x0, x1, y0, y1 = _bounding_box(m.lines)
        plan.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ls=":",
                                     color="0.5", label="survey area"))
        for k, (a, b) in enumerate(m.lines):
            plan.plot([a.real, b.real], [a.imag, b.imag], color="0.6", lw=4, alpha=0.6,
                      solid_capstyle="butt", label="planned lines" if k == 0 else None)
        plan.plot(ref.real, ref.imag, "k--", lw=0.8, label="reference")
        plan.plot(p.real[joined], p.imag[joined], "C3", lw=1.0, label="boat: join")
        plan.plot(p.real[~joined], p.imag[~joined], "C0", lw=1.0, label="boat")
        plan.set(xlabel="x [m] (east)", ylabel="y [m] (north)", aspect="equal")
        plan.legend(fontsize=8)
        plan.grid(True, alpha=0.3)
        xte = 100.0 * cross_track_along(t, p, m.lines)
        a1 = fig.add_subplot(2, 2, 2)
        a1.plot(t, xte, "C0.", ms=1.5)
        a1.set(ylabel="cross-track [cm]", title=f"along the lines: "
               f"{100 * row['rms_cross_track_m']:.2f} cm RMS, "
               f"{100 * row['max_cross_track_m']:.2f} max")
        a2 = fig.add_subplot(2, 2, 4, sharex=a1)
        a2.plot(t, log.tau_u[sel], "C0", lw=0.8)
        a2.set(xlabel="t [s]", ylabel=r"$\tau_u^*$ [N]",
               title=f"join {row['join_s']:.1f} s: surge force "
                     f"{row['join_min_tau_u']:.1f} to {row['join_max_tau_u']:.1f} N")
        for a in (a1, a2):
            if t.size:
                a.axvspan(t[0], t[0] + row["join_s"], color="C3", alpha=0.1)
            a.grid(True, alpha=0.3)
        fig.suptitle(f"mission {row['mission']} ({row['kind']}, {lines_text(row['lines'])})")
        fig.tight_layout()
        path = out / f"mission_{row['mission']}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths
