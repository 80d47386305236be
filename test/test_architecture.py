"""The tree's layers (README "Where things are") hold: import-linter contracts in
pyproject.toml, checked on the package as it is and on a copy with a wrong import."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO

LINT = Path(sys.executable).parent / "lint-imports"


def _lint(root: Path) -> subprocess.CompletedProcess:
    env = {"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"}
    return subprocess.run([str(LINT), "--config", str(root / "pyproject.toml"), "--no-cache"],
                          cwd=root, env=env, capture_output=True, text=True, timeout=300)


def _copy(tmp_path: Path) -> Path:
    root = tmp_path / "tree"
    root.mkdir()
    for name in ("heol_usv_ros", "sim_node"):
        shutil.copytree(REPO / name, root / name,
                        ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / "pyproject.toml", root)
    return root


def test_every_layering_contract_is_kept():
    proc = _lint(REPO)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 broken" in proc.stdout


@pytest.mark.parametrize("module,line,contract", [
    ("heol_usv_ros/control/flatness.py", "import rclpy", "ROS-free"),
    ("heol_usv_ros/control/laws.py", "import heol_usv_ros.tools.metrics", "ROS-free"),
    ("sim_node/dynamics.py", "import heol_usv_ros.control.laws", "never imports a control"),
    ("heol_usv_ros/nodes/guidance.py", "import heol_usv_ros.tools.run", "Nodes never"),
    ("heol_usv_ros/contract/topics.py", "import nav_msgs.msg", "contract is ROS-free"),
])
def test_a_wrong_import_breaks_its_contract(tmp_path, module, line, contract):
    root = _copy(tmp_path)
    path = root / module
    text = path.read_text()
    # After the module docstring and `from __future__`, where an import would go.
    anchor = "from __future__ import annotations\n"
    assert anchor in text
    path.write_text(text.replace(anchor, anchor + line + "\n", 1))
    proc = _lint(root)
    assert proc.returncode != 0, proc.stdout
    broken = [ln for ln in proc.stdout.splitlines() if ln.endswith("BROKEN")]
    assert any(contract in ln for ln in broken), proc.stdout
