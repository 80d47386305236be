"""`guidance_los` node: line-of-sight path following + PID surge speed (baseline).

The same topics as `guidance` (odom and reference/trajectory in; cmd/surge_force and
cmd/heading out), so it replaces it one for one; run the `autopilot` with `type: pid` for
the handbook's PID heading loop. Node name `los_guidance`.
"""

from __future__ import annotations

import math
from dataclasses import fields

from .guidance_node import GuidanceNode
from .health import PARAMS as HEALTH_PARAMS
from .los import LosGuidance, LosParams
from .ros_common import Param, run_node
from .trajectory import SampledReference

_D = LosParams()
PARAMS = (
    Param("lookahead_m", _D.lookahead_m, "lookahead distance Delta [m] of the LOS law",
          1e-3, 1e4),
    Param("kp_u", _D.kp_u, "surge-speed proportional gain [1/s]", 0.0, 1e4),
    Param("ki_u", _D.ki_u, "surge-speed integral gain [1/s^2]", 0.0, 1e4),
    Param("beta_u", _D.beta_u, "surge damping beta_u [1/s] (speed feed-forward)", 0.0, 1e4),
    Param("m_u", _D.m_u, "surge mass m_u [kg] (1 for reduced-parameter vessels)", 0.0, 1e9),
    Param("surge_force_max", _D.surge_force_max, "largest forward tau_u [N] (inf: no limit)",
          0.0, math.inf),
    Param("surge_force_min", _D.surge_force_min, "largest reverse tau_u [N], negative",
          -math.inf, 0.0),
    Param("period_s", _D.period_s, "control period [s]: the odometry period", 1e-4, 10.0),
    Param("path_step_s", _D.path_step_s, "sampling of the reference's track [s]", 1e-3, 10.0),
    Param("search_ahead_m", _D.search_ahead_m, "how far along the track the closest point "
          "is searched [m]", 1e-3, 1e5),
    Param("frame_id", "odom", "world frame of odometry and reference", read_only=True),
    *HEALTH_PARAMS,
)
_CORE = tuple(f.name for f in fields(LosParams))


class LosGuidanceNode(GuidanceNode):
    NAME = "los_guidance"
    PARAMS = PARAMS

    def make_core(self, values: dict):
        return LosGuidance(LosParams(**{k: values[k] for k in _CORE}))

    def describe(self) -> str:
        p = self.core.params
        return (f"line of sight, lookahead {p.lookahead_m} m, surge speed PI kp {p.kp_u} 1/s, "
                f"ki {p.ki_u} 1/s^2")

    def on_reference(self, ref: SampledReference) -> None:
        self.core.set_reference(ref, ref.times[0], ref.t_end)
        self.core.reset()


def main(args: list[str] | None = None) -> int:
    return run_node(LosGuidanceNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
