"""Analysis throughput on a one-hour 100 Hz S2 bag, beside a plain AnyReader loop.

    .venv/bin/python bench/analyze_bag.py [--hours H] [--bag PATH]

The bag (MCAP, the topics `heol-usv run` records) is written once from an offline S2 run
of that length and kept at --bag (default /tmp/heol_bench_s2_1h). Target (issue 4): the
hour analysed in < 30 s.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np


def write_bag(path: Path, hours: float) -> int:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from heol_usv_ros.tools.scenario import load_scenario
    from heol_usv_ros.tools.simulate import run_offline

    s = load_scenario("s2_otter_circle")
    s = replace(s, duration_s=3600.0 * hours)
    print(f"writing {path}: offline S2 for {s.duration_s:g} s ...", flush=True)
    log = run_offline(s)
    ts = get_typestore(Stores.ROS2_JAZZY)
    T = ts.types
    G = "geometry_msgs/msg/"
    ser = ts.serialize_cdr
    vec = lambda x=0.0, y=0.0, z=0.0: T[G + "Vector3"](x=x, y=y, z=z)  # noqa: E731
    cov = np.zeros(36)
    n = 0
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {name: w.add_connection(name, kind, typestore=ts) for name, kind in (
            ("/odom", "nav_msgs/msg/Odometry"), ("/sim/ground_truth", "nav_msgs/msg/Odometry"),
            ("/sim/disturbance", G + "Vector3Stamped"),
            ("/heol/disturbance_estimate", G + "Vector3Stamped"),
            ("/heol/tracking_error", G + "Vector3Stamped"),
            ("/cmd/surge_force", G + "WrenchStamped"), ("/cmd/yaw_moment", G + "WrenchStamped"),
            ("/cmd/heading", G + "QuaternionStamped"), ("/clock", "rosgraph_msgs/msg/Clock"),
            ("/reference/trajectory", "trajectory_msgs/msg/MultiDOFJointTrajectory"))}
        pts = []
        for k in range(int(s.duration_s * 10) + 101):
            t = 0.1 * k
            p, v, a = s.reference.sample(t)
            ns = round(t * 1e9)
            pts.append(T["trajectory_msgs/msg/MultiDOFJointTrajectoryPoint"](
                transforms=[T[G + "Transform"](translation=vec(p.real, p.imag),
                                              rotation=T[G + "Quaternion"](x=0.0, y=0.0, z=0.0,
                                                                         w=1.0))],
                velocities=[T[G + "Twist"](linear=vec(v.real, v.imag), angular=vec())],
                accelerations=[T[G + "Twist"](linear=vec(a.real, a.imag), angular=vec())],
                time_from_start=T["builtin_interfaces/msg/Duration"](sec=ns // 10**9,
                                                                     nanosec=ns % 10**9)))
        Header, Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
        ref = T["trajectory_msgs/msg/MultiDOFJointTrajectory"](
            header=Header(stamp=Time(sec=0, nanosec=0), frame_id="odom"),
            joint_names=["base_link"], points=pts)
        w.write(conns["/reference/trajectory"], 0, ser(ref, ref.__msgtype__))
        for t, pos, psi, psi_ref, tau_u, tau_r, fh, dist, rp in zip(
                log.t, log.position, log.psi, log.psi_ref, log.tau_u, log.tau_r, log.F_hat,
                log.disturbance, log.reference):
            ns = round(t * 1e9)
            stamp = Time(sec=ns // 10**9, nanosec=ns % 10**9)
            h_odom, h_body = Header(stamp=stamp, frame_id="odom"), \
                Header(stamp=stamp, frame_id="base_link")
            q = T[G + "Quaternion"](x=0.0, y=0.0, z=math.sin(psi / 2), w=math.cos(psi / 2))
            odom = T["nav_msgs/msg/Odometry"](
                header=h_odom, child_frame_id="base_link",
                pose=T[G + "PoseWithCovariance"](pose=T[G + "Pose"](
                    position=T[G + "Point"](x=pos.real, y=pos.imag, z=0.0), orientation=q),
                    covariance=cov),
                twist=T[G + "TwistWithCovariance"](twist=T[G + "Twist"](
                    linear=vec(2.0), angular=vec()), covariance=cov))
            raw = ser(odom, odom.__msgtype__)
            w.write(conns["/odom"], ns, raw)
            w.write(conns["/sim/ground_truth"], ns, raw)
            for name, z in (("/sim/disturbance", dist), ("/heol/disturbance_estimate", fh),
                            ("/heol/tracking_error", rp - pos)):
                m = T[G + "Vector3Stamped"](header=h_odom, vector=vec(z.real, z.imag))
                w.write(conns[name], ns, ser(m, m.__msgtype__))
            for name, f, tq in (("/cmd/surge_force", tau_u, 0.0), ("/cmd/yaw_moment", 0.0,
                                                                    tau_r)):
                m = T[G + "WrenchStamped"](header=h_body, wrench=T[G + "Wrench"](
                    force=vec(f), torque=vec(0.0, 0.0, tq)))
                w.write(conns[name], ns, ser(m, m.__msgtype__))
            qr = T[G + "QuaternionStamped"](header=h_odom, quaternion=T[G + "Quaternion"](
                x=0.0, y=0.0, z=math.sin(psi_ref / 2), w=math.cos(psi_ref / 2)))
            w.write(conns["/cmd/heading"], ns, ser(qr, qr.__msgtype__))
            c = T["rosgraph_msgs/msg/Clock"](clock=stamp)
            w.write(conns["/clock"], ns, ser(c, c.__msgtype__))
            n += 10
    return n + 1


def plain_loop(path: Path) -> tuple[float, int]:
    """The straightforward way: AnyReader, deserialize every message of the needed topics."""
    from rosbags.highlevel import AnyReader

    need = {"/odom", "/sim/ground_truth", "/reference/trajectory", "/heol/disturbance_estimate",
            "/sim/disturbance", "/cmd/heading", "/cmd/surge_force", "/cmd/yaw_moment"}
    t0 = time.perf_counter()
    n = 0
    with AnyReader([path]) as reader:
        conns = [c for c in reader.connections if c.topic in need]
        for conn, _, raw in reader.messages(connections=conns):
            reader.deserialize(raw, conn.msgtype)
            n += 1
    return time.perf_counter() - t0, n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--bag", default=None)
    args = parser.parse_args()
    path = Path(args.bag or f"/tmp/heol_bench_s2_{args.hours:g}h")
    if not (path / "metadata.yaml").exists():
        t0 = time.perf_counter()
        total = write_bag(path, args.hours)
        print(f"  {total} messages written in {time.perf_counter() - t0:.0f} s")

    from heol_usv_ros.tools.bags import read_run
    from heol_usv_ros.tools.metrics import tracking_metrics

    t0 = time.perf_counter()
    log = read_run(path, progress=False)
    m = tracking_metrics(log, 60.0, "s2", "heol")
    ours = time.perf_counter() - t0
    plain, n = plain_loop(path)
    size = sum(p.stat().st_size for p in path.iterdir()) / 2**20
    print(f"bag {path}: {log.t.size} samples ({log.t[-1]:.0f} s at 100 Hz), {size:.0f} MiB, "
          f"{n} messages on the analysed topics")
    print(f"  heol-usv analyze (read + metrics): {ours:6.1f} s  {n / ours / 1e3:7.0f} k msg/s"
          f"   [target: the hour in < 30 s]")
    print(f"  plain AnyReader + deserialize    : {plain:6.1f} s  {n / plain / 1e3:7.0f} k msg/s"
          f"   (no metrics)")
    print(f"  ratio: {plain / ours:.1f}x; RMS after 60 s {m['rms_error_m']:.5f} m")


if __name__ == "__main__":
    main()
