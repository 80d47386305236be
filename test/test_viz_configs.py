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


def test_the_views_for_a_namespace_name_the_vessels_topics_under_it(tmp_path):
    import subprocess
    import sys

    from heol_usv_ros.tools.viz import namespaced_topics

    out = tmp_path / "usv1"
    proc = subprocess.run([sys.executable, "-m", "heol_usv_ros.tools.cli", "viz",
                           "--namespace", "usv1", "--out", str(out)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    rviz = yaml.safe_load((out / "heol_usv.rviz").read_text())
    named = {d["Topic"]["Value"] for d in rviz["Visualization Manager"]["Displays"]
             if "Topic" in d}
    assert named == {"/usv1/reference/path", "/usv1/viewer/track", "/usv1/viewer/markers"}
    fox = (out / "heol_usv.foxglove.json").read_text()
    topics_named = set(re.findall(r'"(/[a-z0-9_/]+)[."]', fox))
    shipped = set(re.findall(r'"(/[a-z_/]+)[."]',
                             (VIZ / "heol_usv.foxglove.json").read_text()))
    # Each shipped topic once: under /usv1 when it is the vessel's, as it was otherwise.
    assert topics_named == {f"/usv1{t}" if t in namespaced_topics() else t for t in shipped}
    assert "/diagnostics" in topics_named and "/usv1/cmd/surge_force" in topics_named
    assert '"/usv1/cmd/surge_force.wrench.force.x"' in fox


def test_the_root_namespace_gives_the_shipped_views_back():
    from heol_usv_ros.tools.viz import foxglove_layout, rviz_config

    fox = (VIZ / "heol_usv.foxglove.json").read_text()
    assert json.loads(foxglove_layout(fox, "/")) == json.loads(fox)
    rviz = (VIZ / "heol_usv.rviz").read_text()
    assert yaml.safe_load(rviz_config(rviz, "")) == yaml.safe_load(rviz)
