"""The generated tables of doc/parameters.md (topics, node parameters):
`python -m heol_usv_ros.tools.docs`.

A test checks that doc/parameters.md holds exactly this output, so the tables cannot drift. Made
from the declarations alone (`contract/parameters.py`, `sim_node/parameters.py`): no node
is imported.
"""

from __future__ import annotations

from heol_usv_ros.contract import parameters
from heol_usv_ros.contract.topics import markdown_table
from sim_node.parameters import PARAMS as SIM

NODES = (("sim", SIM), ("guidance", parameters.GUIDANCE),
         ("autopilot", parameters.AUTOPILOT), ("trajectory", parameters.TRAJECTORY),
         ("recorder", parameters.RECORDER), ("allocator", parameters.ALLOCATOR),
         ("gnss_odometry", parameters.GNSS_ODOMETRY), ("viewer", parameters.VIEWER),
         ("ned_odometry", parameters.NED_ODOMETRY),
         ("normalised_wrench", parameters.NORMALISED_WRENCH),
         ("guidance_los", parameters.LOS_GUIDANCE), ("controllers", parameters.CONTROLLERS))


def parameter_tables() -> str:
    out = []
    for name, params in NODES:
        out.append(f"#### `{name}`\n\n| parameter | default | range | description |\n"
                   "|---|---|---|---|")
        for p in params:
            rng = "" if p.lo is None and p.hi is None else f"[{p.lo:g}, {p.hi:g}]"
            default = p.default
            if isinstance(default, list) and len(default) > 4:
                default = "(the topic table)"
            ro = " (read-only)" if p.read_only else ""
            out.append(f"| `{p.name}` | `{default}` | {rng} | {p.description}{ro} |")
        out.append("")
    return "\n".join(out).rstrip()


def main() -> None:
    print(markdown_table())
    print()
    print(parameter_tables())


if __name__ == "__main__":
    main()
