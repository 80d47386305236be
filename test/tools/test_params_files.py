"""config/*.params.yaml are what `heol-usv params` generates (no drift from the scenarios),
and they apply in any namespace."""

import ast

import pytest
import yaml
from conftest import REPO

from heol_usv_ros.tools.cli import main


@pytest.mark.parametrize("name", ["s1_hovercraft_line", "s2_otter_circle", "s3_otter_figure8",
                                  "s4_otter_survey", "s5_otter_survey_mission"])
def test_config_params_file_matches_scenario(name, tmp_path):
    out = tmp_path / "p.yaml"
    assert main(["params", name, "--out", str(out)]) == 0
    assert (REPO / "config" / f"{name}.params.yaml").read_text() == out.read_text(), \
        f"regenerate with: heol-usv params {name} --out config/{name}.params.yaml"
    data = yaml.safe_load(out.read_text())
    assert all(key.startswith("/**") for key in data)  # any namespace
    for node in ("guidance", "autopilot", "trajectory", "sim", "flatness_pid_guidance",
                 "los_guidance"):
        assert f"/**/{node}" in data
    assert ("/**/allocator" in data) == name.startswith(("s3", "s4", "s5"))  # thruster vessels


def test_launch_file_is_valid_python_with_a_launch_description():
    tree = ast.parse((REPO / "launch" / "heol_usv.launch.py").read_text())
    names = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in names


def test_doc_tables_are_the_generated_ones():
    from heol_usv_ros.contract.topics import markdown_table
    from heol_usv_ros.tools.docs import parameter_tables

    doc = (REPO / "doc" / "parameters.md").read_text()
    assert markdown_table() in doc and parameter_tables() in doc, \
        "regenerate the tables of doc/parameters.md: python -m heol_usv_ros.tools.docs --write"


def test_docs_write_regenerates_stale_tables_and_keeps_the_prose():
    from heol_usv_ros.tools.docs import regenerated

    doc = (REPO / "doc" / "parameters.md").read_text()
    assert regenerated(doc) == doc  # the shipped file is the generated one
    stale = doc.replace("| `odom_timeout_s` | `0.5` |", "| `odom_timeout_s` | `9.9` |", 1)
    stale = stale.replace("| `odom` | nav_msgs/Odometry |", "| `odom` | nav_msgs/Old |", 1)
    assert stale != doc and regenerated(stale) == doc
