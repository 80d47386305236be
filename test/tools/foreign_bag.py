"""A bag as `ros2 bag record` on a foreign graph would write it (rosbags, sqlite3 storage,
no params.yaml beside it), from an offline run: odom, the reference, the surge force, and
missions (nav_msgs/Path) where given."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def write_foreign_bag(bag: Path, scenario, log,
                      missions: list[tuple[float, str, list[tuple[float, float]]]] = (),
                      states: list[tuple[float, str, int]] = ()) -> None:
    """`missions`: (bag time [s], frame_id, [(x, y), ...]) on /mission; `states`: (bag
    time [s], state, re-plans so far) of the trajectory node's /diagnostics reports."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    T = ts.types
    s = scenario
    Time = T["builtin_interfaces/msg/Time"]
    Header = T["std_msgs/msg/Header"]
    G = "geometry_msgs/msg/"

    def header(ns, frame="odom"):
        return Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame)

    def vec(x=0.0, y=0.0, z=0.0):
        return T[G + "Vector3"](x=x, y=y, z=z)

    def quat(psi):
        return T[G + "Quaternion"](x=0.0, y=0.0, z=math.sin(psi / 2), w=math.cos(psi / 2))

    with Writer(bag, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.SQLITE3) as w:
        c_odom = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=ts)
        c_ref = w.add_connection("/reference/trajectory",
                                 "trajectory_msgs/msg/MultiDOFJointTrajectory", typestore=ts)
        c_surge = w.add_connection("/cmd/surge_force", G + "WrenchStamped", typestore=ts)
        if missions:
            c_mission = w.add_connection("/mission", "nav_msgs/msg/Path", typestore=ts)
            for t_s, frame, pts in missions:
                ns = round(t_s * 1e9)
                poses = [T[G + "PoseStamped"](header=header(ns, frame), pose=T[G + "Pose"](
                    position=T[G + "Point"](x=x, y=y, z=0.0), orientation=quat(0.0)))
                    for x, y in pts]
                path = T["nav_msgs/msg/Path"](header=header(ns, frame), poses=poses)
                w.write(c_mission, ns, ts.serialize_cdr(path, path.__msgtype__))
        if states:
            c_diag = w.add_connection("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
                                      typestore=ts)
            D = "diagnostic_msgs/msg/"
            for t_s, state, replans in states:
                ns = round(t_s * 1e9)
                st = T[D + "DiagnosticStatus"](
                    level=0, name="/trajectory", message=f"mission 1 (survey): {state}",
                    hardware_id="", values=[
                        T[D + "KeyValue"](key=k, value=v) for k, v in (
                            ("mission", "1"), ("state", state), ("replans", str(replans)))])
                arr = T[D + "DiagnosticArray"](header=header(ns), status=[st])
                w.write(c_diag, ns, ts.serialize_cdr(arr, arr.__msgtype__))
        pts = []
        for k in range(0, 401):
            t = 0.1 * k
            p, v, a = s.reference.sample(t)
            pts.append(T["trajectory_msgs/msg/MultiDOFJointTrajectoryPoint"](
                transforms=[T[G + "Transform"](translation=vec(p.real, p.imag),
                                              rotation=quat(0.0))],
                velocities=[T[G + "Twist"](linear=vec(v.real, v.imag), angular=vec())],
                accelerations=[T[G + "Twist"](linear=vec(a.real, a.imag), angular=vec())],
                time_from_start=T["builtin_interfaces/msg/Duration"](
                    sec=int(round(t * 10)) // 10, nanosec=(int(round(t * 10)) % 10) * 10**8)))
        ref = T["trajectory_msgs/msg/MultiDOFJointTrajectory"](
            header=header(0), joint_names=["base_link"], points=pts)
        w.write(c_ref, 0, ts.serialize_cdr(ref, ref.__msgtype__))
        cov = np.zeros(36)
        for t, pos, psi, tau in zip(log.t, log.position, log.psi, log.tau_u):
            ns = round(t * 1e9)
            odom = T["nav_msgs/msg/Odometry"](
                header=header(ns), child_frame_id="base_link",
                pose=T[G + "PoseWithCovariance"](pose=T[G + "Pose"](
                    position=T[G + "Point"](x=pos.real, y=pos.imag, z=0.0),
                    orientation=quat(psi)), covariance=cov),
                twist=T[G + "TwistWithCovariance"](twist=T[G + "Twist"](
                    linear=vec(), angular=vec()), covariance=cov))
            w.write(c_odom, ns, ts.serialize_cdr(odom, odom.__msgtype__))
            wr = T[G + "WrenchStamped"](header=header(ns, "base_link"), wrench=T[G + "Wrench"](
                force=vec(tau), torque=vec()))
            w.write(c_surge, ns, ts.serialize_cdr(wr, wr.__msgtype__))
