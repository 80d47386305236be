"""The shipped RViz config and Foxglove layout (config/viz/) read, and name only topics the
graph publishes (the topic table's, the viewer's), at the root namespace."""

from __future__ import annotations

import json
import re

import yaml
from conftest import REPO

from heol_usv_ros.contract import topics

VIZ = REPO / "config" / "viz"
VIEWER = {"/viewer/track", "/viewer/markers", "/viewer/fix"}
PUBLISHED = {("/" + t.name).replace("//", "/") for t in topics.ALL} | VIEWER


def _panels(tree) -> list[str]:
    if isinstance(tree, str):
        return [tree]
    return _panels(tree["first"]) + _panels(tree["second"])


def test_the_foxglove_layout_names_published_topics_and_lays_out_every_panel():
    layout = json.loads((VIZ / "heol_usv.foxglove.json").read_text())
    config = layout["configById"]
    assert sorted(_panels(layout["layout"])) == sorted(config)
    named = set(re.findall(r'"(/[a-z_/]+)[."]', json.dumps(config)))
    assert named and named <= PUBLISHED, named - PUBLISHED
    paths = [p["value"] for c in config.values() for p in c.get("paths", [])]
    # Message paths are topic + fields of its type: the error's norm, the commands, F_hat.
    assert "/heol/tracking_error.vector.z" in paths
    assert "/cmd/surge_force.wrench.force.x" in paths


def test_the_rviz_config_names_published_topics_in_the_odom_frame():
    rviz = yaml.safe_load((VIZ / "heol_usv.rviz").read_text())
    manager = rviz["Visualization Manager"]
    assert manager["Global Options"]["Fixed Frame"] == "odom"
    named = {d["Topic"]["Value"] for d in manager["Displays"] if "Topic" in d}
    assert named == {"/reference/path", "/viewer/track", "/viewer/markers"}
    assert named <= PUBLISHED
    reference = next(d for d in manager["Displays"]
                     if d.get("Topic", {}).get("Value") == "/reference/path")
    assert reference["Topic"]["Durability Policy"] == "Transient Local"  # latched
