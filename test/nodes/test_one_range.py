"""One home for each parameter's range (issue 20): a value outside a declared range is
refused by the scenario loader and by the node, with the same one-line reason; a value
inside it is taken by both. In-process nodes (no executor needed to declare)."""

from __future__ import annotations

import copy
import math

import pytest
import yaml
from conftest import REPO

from heol_usv_ros.control.autopilot import AutopilotParams
from heol_usv_ros.control.guidance import GuidanceParams
from heol_usv_ros.control.laws import IpdParams
from heol_usv_ros.declare import params_of
from heol_usv_ros.validation import ConfigError

S3 = yaml.safe_load((REPO / "config" / "s3_otter_figure8.yaml").read_text())


def _outside(p) -> float:
    if p.hi is not None and math.isfinite(p.hi):
        return float(p.hi) * 10.0 + 1.0
    return float(p.lo) - 1.0


CASES = [("controller", p) for cls in (GuidanceParams, IpdParams) for p in params_of(cls)
         if isinstance(p.default, float) and p.name != "period_s"] + \
        [("autopilot", p) for p in params_of(AutopilotParams) if isinstance(p.default, float)]


@pytest.mark.parametrize("section, p", CASES, ids=[f"{s}.{p.name}" for s, p in CASES])
def test_out_of_range_is_refused_by_loader_and_node_alike(ros_env, section, p):
    import rclpy

    from heol_usv_ros.tools.scenario import scenario_from_dict

    bad = _outside(p)
    reason = f"{p.name}: {bad!r} is outside its declared range"
    data = copy.deepcopy(S3)
    data.setdefault(section, {})[p.name] = bad
    with pytest.raises(ConfigError) as loader:
        scenario_from_dict(data)
    assert reason in str(loader.value) and "\n" not in str(loader.value)
    rclpy.init(args=["--ros-args", "-p", f"{p.name}:={bad!r}"])
    try:
        if section == "autopilot":
            from heol_usv_ros.nodes.autopilot import AutopilotNode as make
        else:
            from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

            def make():
                return GuidanceNode(HEOL)
        with pytest.raises(ConfigError) as node:
            make().destroy_node()
        assert reason in str(node.value), (str(loader.value), str(node.value))
    finally:
        rclpy.try_shutdown()


def test_inside_the_range_both_take_it(ros_env):
    import rclpy

    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode
    from heol_usv_ros.tools.scenario import scenario_from_dict

    data = copy.deepcopy(S3)
    data["controller"]["fhat_std"] = 0.07
    assert scenario_from_dict(data).controller.params_of().fhat_std == 0.07
    rclpy.init(args=["--ros-args", "-p", "fhat_std:=0.07"])
    try:
        node = GuidanceNode(HEOL)
        assert node.get_parameter("fhat_std").value == 0.07
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


@pytest.mark.parametrize("section, name, bad", [
    ("controller", "beta", 0.0), ("controller", "m_u", 0.0),
    ("controller", "surge_force_max", math.inf), ("controller", "surge_force_min", -math.inf),
    ("autopilot", "yaw_moment_max", math.inf), ("autopilot", "I_r", 0.0)])
def test_ranges_keep_physical_sense(ros_env, section, name, bad):
    # Issue 20: beta 0 and infinite force limits were declared in range (a guidance told
    # surge_force_max inf published 273 729 N for a 239 N vessel); now both refuse them.
    import rclpy

    from heol_usv_ros.tools.scenario import scenario_from_dict

    data = copy.deepcopy(S3)
    data.setdefault(section, {})[name] = bad
    with pytest.raises(ConfigError, match=f"{name}: {bad!r} is outside its declared range"):
        scenario_from_dict(data)
    rclpy.init(args=["--ros-args", "-p", f"{name}:={bad!r}".replace("inf", ".inf")])
    try:
        if section == "autopilot":
            from heol_usv_ros.nodes.autopilot import AutopilotNode as make
        else:
            from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

            def make():
                return GuidanceNode(HEOL)
        with pytest.raises(ConfigError, match=f"{name}: .* is outside its declared range"):
            make().destroy_node()
    finally:
        rclpy.try_shutdown()
