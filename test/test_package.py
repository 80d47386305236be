"""package.xml declares what the code imports, with keys rosdep resolves; the repository
is self-contained (license, no link out of the tree)."""

from __future__ import annotations

import ast
import re
import sys
import xml.etree.ElementTree as ET

from conftest import REPO

#: Third-party imports and the rosdep key that installs each (ros/rosdistro rosdep/*.yaml).
ROSDEP_KEYS = {"numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml",
               "matplotlib": "python3-matplotlib", "tqdm": "python3-tqdm",
               "rosbags": "python3-rosbags-pip", "mcap": "mcap-ros2-support",
               "mcap_ros2": "mcap-ros2-support", "pymap3d": "python3-pymap3d"}
#: Imported only where it is optional, with a one-line error when absent (no rosdep key).
OPTIONAL = {"dask", "distributed", "foxglove"}
#: Imports that are ROS packages of their own name.
ROS_PACKAGES = re.compile(r"^(rclpy|builtin_interfaces|rcl_interfaces|std_srvs|"
                          r"ament_index_python|launch|launch_ros|[a-z0-9_]+_msgs|[a-z0-9_]+_interfaces)$")


def _imports(paths) -> set[str]:
    found = set()
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                found |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found.add(node.module.split(".")[0])
    return found


def _depends(kinds=("exec_depend", "depend")) -> set[str]:
    root = ET.parse(REPO / "package.xml").getroot()
    return {e.text.strip() for k in kinds for e in root.iter(k)}


def test_every_import_of_the_package_is_declared():
    code = [*(REPO / "heol_usv_ros").rglob("*.py"), *(REPO / "sim_node").rglob("*.py"),
            *(REPO / "launch").glob("*.py")]
    stdlib = set(sys.stdlib_module_names)
    ours = {"heol_usv_ros", "sim_node"}
    deps = _depends()
    missing = []
    for name in sorted(_imports(code) - stdlib - ours - OPTIONAL):
        key = name if ROS_PACKAGES.match(name) else ROSDEP_KEYS.get(name)
        if key is None or key not in deps:
            missing.append(f"{name} (key {key})")
    assert not missing, f"imported but not in package.xml: {missing}"


def test_no_rosdep_key_that_does_not_exist():
    # The keys this package once declared and rosdep cannot resolve.
    assert not _depends() & {"python3-rosbags", "python3-mcap", "python3-dask"}


def test_tests_dependencies_are_declared():
    deps = _depends(("test_depend",))
    assert {"python3-pytest", "python3-hypothesis", "domain_coordinator"} <= deps


def test_license_file_and_no_link_out_of_the_repository():
    assert "Apache License" in (REPO / "LICENSE").read_text()
    root = ET.parse(REPO / "package.xml").getroot()
    assert root.find("license").text == "Apache-2.0"
    for doc in [REPO / "README.md", *(REPO / "doc").glob("*.md")]:
        assert "](../shared" not in doc.read_text(), f"{doc.name} links outside the repository"


def test_every_subpackage_is_installed():
    # A new subpackage missing from setup.py installs nodes that cannot import it (the
    # mission layer's did, until this test).
    import ast

    from conftest import REPO

    tree = ast.parse((REPO / "setup.py").read_text())
    subs = next(ast.literal_eval(n.value) for n in ast.walk(tree) if isinstance(n, ast.Assign)
                and getattr(n.targets[0], "id", "") == "SUBPACKAGES")
    found = {p.parent.name for p in (REPO / "heol_usv_ros").glob("*/__init__.py")}
    assert found == set(subs), found ^ set(subs)

