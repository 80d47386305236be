"""The vessel controller composes the stages (guidance -> autopilot -> allocation) and adds
nothing: its step equals the stages run by hand, for HEOL, flatness + PID and LOS alike,
which all implement the one guidance interface."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import pytest

from heol_usv_ros.control.autopilot import AutopilotParams, HeadingAutopilot
from heol_usv_ros.control.controller import make_guidance
from heol_usv_ros.control.guidance import FlatnessGuidance
from heol_usv_ros.control.interface import EstimateCounts, Guidance
from heol_usv_ros.control.los import LosGuidance, LosParams
from heol_usv_ros.control.samples import OdometrySample
from heol_usv_ros.control.vessel_controller import VesselController
from heol_usv_ros.model.thrusters import TwinThrusters, allocate

REPO = Path(__file__).resolve().parents[2]


class Circle:
    """ζ*(t) = 20 e^{i 0.1 t}: a reference with a closed-form velocity and acceleration."""

    def sample(self, t: float):
        z = 20.0 * complex(math.cos(0.1 * t), math.sin(0.1 * t))
        return z, 0.1j * z, -0.01 * z


def _guidances():
    los = LosGuidance(LosParams(m_u=85.5, surge_force_max=200.0, surge_force_min=-100.0))
    los.set_reference(Circle(), 0.0, 100.0)
    return {"heol": make_guidance("heol", m_u=85.5, beta=0.9),
            "pid": make_guidance("pid", m_u=85.5, beta=0.9), "los": los}


def _odometry(k: int) -> OdometrySample:
    t = 0.01 * k
    return OdometrySample(t, 20.0 * math.cos(0.1 * t) + 1.0, 20.0 * math.sin(0.1 * t),
                          0.1 * t + math.pi / 2, 2.0, 0.1, 0.1)


@pytest.mark.parametrize("name", ["heol", "pid", "los"])
def test_one_step_is_the_three_stages_by_hand(name):
    th = TwinThrusters(arm_m=0.395, thrust_max_n=119.7, thrust_min_n=-66.7)
    ap = AutopilotParams(k_psi=5.0, k_r=4.5, I_r=42.65, gamma=1.0, yaw_moment_max=50.0)
    composed = VesselController(_guidances()[name], HeadingAutopilot(ap), th)
    g, pilot = _guidances()[name], HeadingAutopilot(ap)
    ref = Circle().sample
    for k in range(300):
        odom = _odometry(k)
        out = composed.step(odom, ref)
        t, x, y, psi, u, v, r = odom
        cmd = g.step(t, x, y, psi, u, v, *ref(g.reference_time(t)), r)
        tau_r = pilot.step(t, psi, r, cmd.psi_ref)
        assert out.t == t and out.guidance == cmd and out.tau_r == tau_r
        assert out.thrust == allocate(cmd.tau_u, tau_r, th)
    assert any(o != 0.0 for o in out.thrust)


def test_a_vessel_taking_the_wrench_gets_no_thrusts():
    c = VesselController(make_guidance("heol"), HeadingAutopilot(AutopilotParams()))
    assert c.step(_odometry(0), Circle().sample).thrust is None


@pytest.mark.parametrize("cls", [FlatnessGuidance, LosGuidance])
def test_heol_and_los_implement_the_guidance_interface(cls):
    wanted = {n for n in vars(Guidance) if not n.startswith("_")} - {"params"}
    assert wanted <= set(dir(cls)), wanted - set(dir(cls))


def test_estimate_counts_say_which_law_estimates():
    g = _guidances()
    assert g["heol"].estimate_counts() == EstimateCounts(True, 0, 0)
    assert not g["pid"].estimate_counts().estimates
    assert g["los"].estimate_counts() == EstimateCounts(False, 0, 0)
    assert g["los"].odom_latency_s == 0.0 and g["heol"].odom_latency_s == 0.0


def test_the_controller_nodes_do_not_probe_their_core():
    # The interface says what a core offers: no getattr / hasattr in the nodes that host
    # the stages.
    for name in ("guidance", "autopilot", "allocator"):
        tree = ast.parse((REPO / "heol_usv_ros" / "nodes" / f"{name}.py").read_text())
        probes = [c.lineno for c in ast.walk(tree) if isinstance(c, ast.Call)
                  and isinstance(c.func, ast.Name) and c.func.id in ("getattr", "hasattr")]
        assert probes == [], (name, probes)
