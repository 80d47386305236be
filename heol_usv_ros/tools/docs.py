"""The generated tables of doc/parameters.md (topics, node parameters):
`python -m heol_usv_ros.tools.docs` prints them, `--write` puts them in the file.

A test checks that doc/parameters.md holds exactly this output, so the tables cannot drift. Made
from the declarations alone (`contract/parameters.py`, `sim_node/parameters.py`): no node
is imported.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from heol_usv_ros.contract import parameters
from heol_usv_ros.contract.topics import markdown_table
from sim_node.parameters import PARAMS as SIM

NODES = (("sim", SIM), ("guidance", parameters.GUIDANCE),
         ("autopilot", parameters.AUTOPILOT), ("trajectory", parameters.TRAJECTORY),
         ("recorder", parameters.RECORDER), ("allocator", parameters.ALLOCATOR),
         ("gnss_odometry", parameters.GNSS_ODOMETRY), ("viewer", parameters.VIEWER),
         ("ned_odometry", parameters.NED_ODOMETRY),
         ("normalised_wrench", parameters.NORMALISED_WRENCH),
         ("vessel_status", parameters.VESSEL_STATUS),
         ("foxglove_view", parameters.FOXGLOVE_VIEW),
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


DOC = Path(__file__).resolve().parents[2] / "doc" / "parameters.md"


def _table_end(text: str, start: int) -> int:
    """Index just past the markdown table that starts at or after `start`."""
    at = text.index("\n|", start) + 1
    while at < len(text) and text.startswith("|", at):
        nl = text.find("\n", at)
        at = len(text) if nl < 0 else nl + 1
    return at


def regenerated(text: str) -> str:
    """`text` (doc/parameters.md) with its topic table and node tables as generated."""
    topics = text.index("| topic |")
    text = text[:topics] + markdown_table() + "\n" + text[_table_end(text, topics):]
    first = text.index(f"#### `{NODES[0][0]}`")
    last = text.index(f"#### `{NODES[-1][0]}`")
    return text[:first] + parameter_tables() + "\n" + text[_table_end(text, last):]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m heol_usv_ros.tools.docs",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true",
                        help=f"regenerate the tables in place in {DOC}")
    args = parser.parse_args(argv)
    if args.write:
        DOC.write_text(regenerated(DOC.read_text()))
        print(f"wrote {DOC}")
        return
    print(markdown_table())
    print()
    print(parameter_tables())


if __name__ == "__main__":
    main()
