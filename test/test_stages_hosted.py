"""Issue 37: each node hosts its stage of the one VesselController (the guidance `Guide`,
the autopilot `Steer`, the allocator `Allocate`), and no node writes a stage's computation
again: no node calls a core's `step` or `reference_time`, nor the allocation function.
The rule is checked on the nodes as they are and on a copy that breaks it."""

from __future__ import annotations

import ast

from conftest import REPO

NODES = REPO / "heol_usv_ros" / "nodes"
#: The stage each node hosts, by module.
HOSTS = {"guidance.py": "Guide", "autopilot.py": "Steer", "allocator.py": "Allocate"}
#: What only control/vessel_controller.py's stages may call.
STAGE_CALLS = {"step", "reference_time", "allocate"}


def stage_repeats(source: str) -> list[str]:
    """The calls of `source` that repeat a stage: `x.step(...)`, `x.reference_time(...)`,
    `allocate(...)` (the function; `self.allocate(...)`, the hosted stage, is allowed)."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Name) and f.id in STAGE_CALLS:
            out.append(f"line {node.lineno}: {f.id}()")
        elif isinstance(f, ast.Attribute) and f.attr in STAGE_CALLS:
            hosted = (f.attr == "allocate" and isinstance(f.value, ast.Name)
                      and f.value.id == "self")
            if not hosted:
                out.append(f"line {node.lineno}: .{f.attr}()")
    return out


def hosted_stages(source: str) -> set[str]:
    """The VesselController stages `source` imports from control.vessel_controller."""
    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.module == (
                "heol_usv_ros.control.vessel_controller"):
            names |= {a.name for a in node.names}
    return names


def test_no_node_repeats_a_stage():
    found = {p.name: stage_repeats(p.read_text()) for p in sorted(NODES.glob("*.py"))}
    assert {k: v for k, v in found.items() if v} == {}


def test_each_stage_node_hosts_its_stage():
    for module, stage in HOSTS.items():
        assert stage in hosted_stages((NODES / module).read_text()), module


def test_the_check_sees_a_stage_written_again():
    text = (NODES / "guidance.py").read_text()
    marker = "cmd = self.guide(OdometrySample(t, x, y, psi, u, v, r), ref.sample)"
    assert marker in text
    broken = text.replace(marker, "cmd = core.step(t, x, y, psi, u, v, "
                                  "*ref.sample(core.reference_time(t)), r)")
    assert len(stage_repeats(broken)) == 2
    text = (NODES / "allocator.py").read_text()
    assert "self.allocate(tau_u, tau_r)" in text
    assert stage_repeats(text.replace("self.allocate(tau_u, tau_r)",
                                      "allocate(tau_u, tau_r, self.thrusters)", 1))
