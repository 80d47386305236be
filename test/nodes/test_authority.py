"""Command authority: a second node publishing on cmd/surge_force is reported within 1 s
and its commands (and everybody's, on that topic) are not applied."""

from __future__ import annotations

import re
import subprocess
import time

from conftest import REPO

PARAMS_S1 = REPO / "config" / "s1_hovercraft_line.params.yaml"


def test_second_publisher_on_surge_force_is_reported_and_not_applied(ros_env, installed):
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data

    sim = subprocess.Popen([str(installed("sim")), "--ros-args", "--params-file",
                            str(PARAMS_S1), "-p", "mode:=realtime", "-p",
                            "wait_for_subscribers:=0", "-p", "use_sim_time:=false"],
                           env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
    rclpy.init(args=[])
    try:
        legit = rclpy.create_node("guidance_stand_in")
        intruder = rclpy.create_node("intruder")
        watcher = rclpy.create_node("watcher")
        ex = SingleThreadedExecutor()
        for n in (legit, intruder, watcher):
            ex.add_node(n)
        applied, diag = [], []
        watcher.create_subscription(WrenchStamped, "sim/applied_wrench",
                                    lambda m: applied.append((time.monotonic(),
                                                              m.wrench.force.x)), 10)
        watcher.create_subscription(
            DiagnosticArray, "/diagnostics",
            lambda m: diag.extend((time.monotonic(), ord(s.level), s.message)
                                  for s in m.status if s.name.endswith("sim")), 10)
        stamp = []
        watcher.create_subscription(Odometry, "odom", lambda m: stamp.append(m.header.stamp),
                                    qos_profile_sensor_data)
        pub_a = legit.create_publisher(WrenchStamped, "cmd/surge_force", 10)

        def spin(seconds: float, pubs) -> None:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                for pub, value in pubs:
                    msg = WrenchStamped()
                    if stamp:  # commands carry the stamp of the odometry they answer
                        msg.header.stamp = stamp[-1]
                    msg.wrench.force.x = value
                    pub.publish(msg)
                ex.spin_once(timeout_sec=0.01)

        spin(4.0, [(pub_a, 50.0)])  # discovery, then one commanding node
        assert applied and applied[-1][1] == 50.0, applied[-5:]
        pub_b = intruder.create_publisher(WrenchStamped, "cmd/surge_force", 10)
        t_in, t_in_wall = time.monotonic(), time.time()
        spin(2.0, [(pub_a, 50.0), (pub_b, 80.0)])
        errors = [t for t, level, msg in diag if level == 2 and "publishing nodes" in msg
                  and "/intruder" in msg]
        assert errors and errors[0] - t_in < 1.0 + 1.0, diag[-3:]  # checked every 0.2 s,
        # diagnostics published once a second
        late = [v for t, v in applied if t > t_in + 1.0]
        assert late and all(v == 0.0 for v in late), late[-5:]
        intruder.destroy_publisher(pub_b)
        t_out = time.monotonic()
        spin(3.0, [(pub_a, 50.0)])
        assert [v for t, v in applied if t > t_out + 2.0][-1] == 50.0
    finally:
        rclpy.try_shutdown()
        sim.send_signal(2)
        out = sim.communicate(timeout=20)[0]
    # The simulator's log line (its stamp is the wall clock) within 1 s of the intruder.
    line = next(x for x in out.splitlines() if "/intruder" in x and "not applied" in x)
    stamp = float(re.search(r"\[(\d+\.\d+)\]", line).group(1))
    assert stamp - t_in_wall < 1.0, line


def test_ten_short_lived_publishers_never_reach_the_simulated_vessel(ros_env, installed):
    # Reproduction: 4 of 10 publishers living 0.15 s each were never detected, and one
    # pushed the applied surge to 237.5 N. The simulator reads the graph per message: a
    # message sent while cmd/surge_force has two publishing nodes is dropped.
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data

    sim = subprocess.Popen([str(installed("sim")), "--ros-args", "--params-file",
                            str(PARAMS_S1), "-p", "mode:=realtime", "-p",
                            "wait_for_subscribers:=0", "-p", "use_sim_time:=false",
                            "-p", "duration_s:=1000.0"],
                           env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
    rclpy.init(args=[])
    try:
        legit = rclpy.create_node("guidance_stand_in")
        watcher = rclpy.create_node("watcher")
        ex = SingleThreadedExecutor()
        for n in (legit, watcher):
            ex.add_node(n)
        applied = []
        watcher.create_subscription(WrenchStamped, "sim/applied_wrench",
                                    lambda m: applied.append(m.wrench.force.x), 100)
        stamp = []
        watcher.create_subscription(Odometry, "odom", lambda m: stamp.append(m.header.stamp),
                                    qos_profile_sensor_data)
        pub_a = legit.create_publisher(WrenchStamped, "cmd/surge_force", 10)

        def send(pub, value):
            msg = WrenchStamped()
            if stamp:
                msg.header.stamp = stamp[-1]
            msg.wrench.force.x = value
            pub.publish(msg)

        end = time.monotonic() + 4.0
        while time.monotonic() < end or not applied or applied[-1] != 50.0:
            assert time.monotonic() < end + 20.0, "the simulator never applied the command"
            send(pub_a, 50.0)
            ex.spin_once(timeout_sec=0.01)
        for k in range(10):
            intruder = rclpy.create_node(f"intruder_{k}")
            pub = intruder.create_publisher(WrenchStamped, "cmd/surge_force", 10)
            ex.add_node(intruder)
            end = time.monotonic() + 0.15
            while time.monotonic() < end:
                send(pub_a, 50.0)
                send(pub, 237.5)
                ex.spin_once(timeout_sec=0.005)
            ex.remove_node(intruder)
            intruder.destroy_node()
            end = time.monotonic() + 0.5
            while time.monotonic() < end:
                send(pub_a, 50.0)
                ex.spin_once(timeout_sec=0.01)
        assert 237.5 not in applied, "an intruder's command reached the vessel"
        assert applied[-1] == 50.0
    finally:
        rclpy.try_shutdown()
        sim.send_signal(2)
        out = sim.communicate(timeout=20)[0]
    assert "/intruder_" in out  # each one reported (logged) as it came
