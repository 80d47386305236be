"""The controller registry: every controller the ROS graph runs in the `guidance` slot, with
its executable, node name (its section of a params file), law and heading loop. `heol-usv
run --guidance`, `heol-usv compare`, the graph (`contract/graph.py`) and both launch files
read it; the names are the vocabulary's (`control/names.py`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from heol_usv_ros.control.names import law_of
from heol_usv_ros.validation import ConfigError

if TYPE_CHECKING:  # the CLI reads the registry to build its parser: numpy not needed yet
    from heol_usv_ros.control.autopilot import AutopilotParams


@dataclass(frozen=True)
class GraphController:
    """A controller as the graph starts it."""

    name: str  # the vocabulary's
    executable: str  # in the guidance slot (`ros2 run heol_usv_ros EXECUTABLE`)
    node: str  # its node name, and its section of a params file
    los_heading_loop: bool = False  # the autopilot runs the LOS baseline's heading loop

    @property
    def law(self) -> str | None:
        """The guidance law (None: line of sight)."""
        return law_of(self.name)

    def autopilot_overrides(self, autopilot: AutopilotParams | None = None) -> dict[str, Any]:
        """Parameters over the params file's for the autopilot beside it."""
        return los_heading_loop(autopilot) if self.los_heading_loop else {}


REGISTRY: dict[str, GraphController] = {c.name: c for c in (
    GraphController("heol", "guidance", "guidance"),
    GraphController("flatness-pid", "guidance_flatness_pid", "flatness_pid_guidance"),
    GraphController("los-pid", "guidance_los", "los_guidance", los_heading_loop=True),
)}


def graph_controller(name: str, what: str = "guidance") -> GraphController:
    """The registry's entry of `name`; ConfigError naming `what` and the choices."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise ConfigError(f"{what}: {name!r} is not one of {', '.join(REGISTRY)}") from None


def los_heading_loop(autopilot: AutopilotParams | None = None) -> dict[str, Any]:
    """The autopilot parameters the LOS baseline runs with (`control.defaults.los_autopilot`
    of the scenario's autopilot; the default one's when the launcher knows no scenario)."""
    from heol_usv_ros.control.autopilot import AutopilotParams
    from heol_usv_ros.control.defaults import los_autopilot

    ap = los_autopilot(autopilot or AutopilotParams())
    return {"type": ap.type, "k_i": ap.k_i}
