"""The RViz config and Foxglove layout (config/viz/) for a vessel in a namespace (issue 38):
the shipped files name the root namespace's topics; `heol-usv viz --namespace usv1` writes
them with every namespaced topic (the topic table's relative names, the viewer's) under
/usv1, the graph-wide ones (/diagnostics, /clock, /tf) left as they are."""

from __future__ import annotations

import json
import re
from pathlib import Path

import yaml

from heol_usv_ros.contract import topics

#: the viewer's topics (relative: in the vessel's namespace)
VIEWER_TOPICS = ("viewer/track", "viewer/markers", "viewer/fix")
RVIZ, FOXGLOVE = "heol_usv.rviz", "heol_usv.foxglove.json"


def namespaced_topics() -> set[str]:
    """The topics that live in a vessel's namespace, as the root namespace names them."""
    return {"/" + name for name in (*(t.name for t in topics.ALL), *VIEWER_TOPICS)
            if not name.startswith("/")}


def _under(namespace: str, topic: str) -> str:
    ns = namespace.strip("/")
    return f"/{ns}{topic}" if ns and topic in namespaced_topics() else topic


def rviz_config(text: str, namespace: str) -> str:
    """The RViz config `text` with its displays' topics in `namespace`."""
    config = yaml.safe_load(text)
    for display in config["Visualization Manager"]["Displays"]:
        topic = display.get("Topic")
        if topic is not None:
            topic["Value"] = _under(namespace, topic["Value"])
    return yaml.safe_dump(config, sort_keys=False)


def foxglove_layout(text: str, namespace: str) -> str:
    """The Foxglove layout `text` with every topic it names (as a topic or at the start of
    a message path) in `namespace`."""
    config = json.loads(text)

    def renamed(text: str) -> str:
        return re.sub(r"^/[a-z_/]+?(?=\.|$)", lambda m: _under(namespace, m.group(0)), text)

    def walk(node):  # keys too: a 3D panel's settings are keyed by topic
        if isinstance(node, dict):
            return {renamed(k): walk(v) for k, v in node.items()}
        if isinstance(node, list):
            return [walk(v) for v in node]
        return renamed(node) if isinstance(node, str) else node

    return json.dumps(walk(config), indent=2) + "\n"


def write_viz(source: Path, namespace: str, out: Path) -> list[Path]:
    """Both views of `source` (a config/viz folder) for `namespace`, written to `out`."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, convert in ((RVIZ, rviz_config), (FOXGLOVE, foxglove_layout)):
        path = out / name
        path.write_text(convert((source / name).read_text(), namespace))
        written.append(path)
    return written
