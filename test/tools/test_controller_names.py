"""One vocabulary of controller names (`control.names`) for simulate, compare and sweep;
the old `pid` / `pd` of `simulate --controller` still work, with one deprecation line."""

from __future__ import annotations

import json

import pytest

from heol_usv_ros.control.names import CONTROLLERS, controller_name, law_of
from heol_usv_ros.tools.cli import main
from heol_usv_ros.validation import ConfigError


def test_every_name_has_its_law_and_the_old_ones_map_to_new_ones(capsys):
    assert [law_of(c) for c in CONTROLLERS] == ["heol", "heol-riachy", "pd", "pid", None]
    assert controller_name("pid") == "flatness-pid"
    assert "'pid' is deprecated, use 'flatness-pid'" in capsys.readouterr().err
    with pytest.raises(ConfigError, match="mpc.*not one of heol, heol-riachy"):
        controller_name("mpc")


@pytest.mark.parametrize("given, written", [("flatness-pid", "flatness-pid"),
                                            ("pid", "flatness-pid"), ("los-pid", "los-pid")])
def test_simulate_takes_every_name(tmp_path, capsys, given, written):
    out = tmp_path / "o"
    assert main(["simulate", "s1_hovercraft_line", "--controller", given, "--out", str(out),
                 "--no-figures"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["controller"] == written
    err = capsys.readouterr().err
    assert ("deprecated" in err) == (given != written)


def test_simulate_default_names_the_scenarios_own_controller(tmp_path):
    out = tmp_path / "o"
    assert main(["simulate", "s1_hovercraft_line", "--out", str(out), "--no-figures"]) == 0
    assert json.loads((out / "metrics.json").read_text())["controller"] == "heol"


def test_an_unknown_name_is_one_line_and_exit_2(capsys):
    assert main(["simulate", "s1_hovercraft_line", "--controller", "mpc"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--controller: 'mpc' is not one of" in err[0]


def test_a_campaign_takes_the_vocabulary(tmp_path):
    from heol_usv_ros.tools.sweep import campaign_from_dict

    c = campaign_from_dict({"name": "x", "scenarios": ["s1_hovercraft_line"],
                            "controllers": ["heol", "flatness-pd", "pid"],
                            "axes": {"duration_s": [1.0]}})
    assert c.controllers == ("heol", "flatness-pd", "flatness-pid")
    with pytest.raises(ConfigError, match="controllers: 'mpc'"):
        campaign_from_dict({"name": "x", "scenarios": ["s1_hovercraft_line"],
                            "controllers": ["mpc"], "axes": {"duration_s": [1.0]}})
