"""Scenario files: the plant (vessel, environment, run length: `sim_node.plant`) with the
reference, the guidance and the autopilot, in one YAML."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

from heol_usv_ros.config_files import read_yaml, resolve_scenario_path
from heol_usv_ros.control.autopilot import AutopilotParams, autopilot_params_from_dict
from heol_usv_ros.control.controller import ControllerConfig, controller_from_dict
from heol_usv_ros.control.defaults import (
    autopilot_defaults,
    guidance_defaults,
    with_declared_bounds,
)
from heol_usv_ros.control.reference import Reference, reference_from_dict
from heol_usv_ros.mission.session import scripted_from_dict, start_boat
from heol_usv_ros.model.thrusters import ActuatorLimits
from heol_usv_ros.model.vessel import VesselParams
from heol_usv_ros.validation import ConfigError, number, section
from sim_node.environment import Environment
from sim_node.plant import Plant, plant_from_dict


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    settle_after_s: float
    plant: Plant
    reference: Reference
    reference_spec: Mapping[str, Any]
    controller: ControllerConfig
    autopilot: AutopilotParams

    @property
    def duration_s(self) -> float:
        return self.plant.duration_s

    @property
    def period_s(self) -> float:
        return self.plant.period_s

    @property
    def vessel(self) -> VesselParams:
        return self.plant.vessel

    @property
    def limits(self) -> ActuatorLimits:
        return self.plant.limits

    @property
    def environment(self) -> Environment:
        return self.plant.environment

    @property
    def initial_state(self) -> tuple[float, ...]:
        return self.plant.initial_state

    def with_law(self, law: str) -> Scenario:
        return replace(self, controller=self.controller.with_law(law))

    def with_controller(self, **values: Any) -> Scenario:
        """The scenario with flat controller values changed (as in its `controller:`); a
        new `odom_latency_s` is the autopilot's too, as in a scenario file."""
        s = replace(self, controller=self.controller.updated(**values))
        if "odom_latency_s" in values:
            s = replace(s, autopilot=replace(s.autopilot,
                                             odom_latency_s=float(values["odom_latency_s"])))
        return s

    def with_plant(self, **changes: Any) -> Scenario:
        """The scenario with plant fields replaced (environment, initial_state, ...)."""
        return replace(self, plant=replace(self.plant, **changes))


def load_scenario(name_or_path: str) -> Scenario:
    """Read and validate a scenario; ConfigError names the file and the offending key."""
    path = resolve_scenario_path(name_or_path)
    data = read_yaml(path)
    try:
        return scenario_from_dict(section(data, "scenario"), default_name=path.stem)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def scenario_from_dict(data: Mapping[str, Any], default_name: str = "scenario") -> Scenario:
    plant = plant_from_dict(data, default_name)
    settle = number(data, "settle_after_s", default=0.0, lo=0.0, hi=plant.duration_s)
    ref_spec = section(data.get("reference"), "reference")
    if ref_spec.get("type") == "mission":  # planned by the mission layer from the start
        reference = scripted_from_dict(ref_spec, start_boat(plant.initial_state))
    else:
        reference = reference_from_dict(ref_spec)
    # The controller knows the vessel: its β defaults to β_u, its masses to the vessel's.
    ctrl = dict(section(data.get("controller"), "controller"))
    if "period_s" in ctrl:
        raise ConfigError("controller.period_s: set control_period_s at the top level instead")
    controller = controller_from_dict(
        ctrl, guidance_defaults(plant.vessel, plant.limits, plant.period_s))
    # One declared latency serves both loops (the autopilot section may say otherwise).
    ap = section(data.get("autopilot"), "autopilot")
    autopilot = autopilot_params_from_dict(
        ap, autopilot_defaults(plant.vessel, plant.limits, controller.guidance.odom_latency_s))
    controller, autopilot = with_declared_bounds(controller, autopilot, set(ctrl), set(ap),
                                                 plant.vessel.through_allocator)
    return Scenario(name=plant.name, description=str(data.get("description", "")),
                    settle_after_s=settle, plant=plant, reference=reference,
                    reference_spec=ref_spec, controller=controller, autopilot=autopilot)
