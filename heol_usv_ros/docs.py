"""The README's generated tables (topics, node parameters): `python -m heol_usv_ros.docs`.

A test checks that README.md holds exactly this output, so the tables cannot drift.
"""

from __future__ import annotations


def parameter_tables() -> str:
    from sim_node import node as sim

    from . import (
        allocator_node,
        autopilot_node,
        guidance_node,
        los_node,
        recorder_node,
        trajectory_node,
    )

    out = []
    for mod, name in ((sim, "sim"), (guidance_node, "guidance"), (autopilot_node, "autopilot"),
                      (trajectory_node, "trajectory"), (recorder_node, "recorder"),
                      (allocator_node, "allocator"), (los_node, "guidance_los")):
        out.append(f"#### `{name}`\n\n| parameter | default | range | description |\n"
                   "|---|---|---|---|")
        for p in mod.PARAMS:
            rng = "" if p.lo is None and p.hi is None else f"[{p.lo:g}, {p.hi:g}]"
            default = p.default
            if isinstance(default, list) and len(default) > 4:
                default = "(the topic table)"
            ro = " (read-only)" if p.read_only else ""
            out.append(f"| `{p.name}` | `{default}` | {rng} | {p.description}{ro} |")
        out.append("")
    return "\n".join(out).rstrip()


def main() -> None:
    from .topics import markdown_table

    print(markdown_table())
    print()
    print(parameter_tables())


if __name__ == "__main__":
    main()
