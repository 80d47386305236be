"""Where the shipped configuration lives, and reading a YAML file with a one-line error."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from heol_usv_ros.validation import ConfigError


def config_dir() -> Path:
    """The package's `config/` folder: the installed share directory, else the source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory

        share = Path(get_package_share_directory("heol_usv_ros")) / "config"
        if share.is_dir():
            return share
    except Exception:  # noqa: BLE001 - no ament index (plain pip install, no ROS): use the tree
        pass
    return Path(__file__).resolve().parent.parent / "config"


def resolve_scenario_path(name_or_path: str) -> Path:
    """A YAML path as given, or `config/<name>.yaml`."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    return config_dir() / f"{name_or_path}.yaml"


def read_yaml(path: Path, what: str = "scenario") -> Any:
    """The parsed file; ConfigError (one line: file, line, problem) if unreadable or malformed."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read {what} ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a UTF-8 text file (byte {exc.start}): not a "
                          f"{what}") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{path}:{where} malformed YAML ({problem})") from None


def writable_output(path: Path, what: str = "--out") -> Path:
    """`path` (a folder, made if needed) once a file can be written in it; ConfigError
    (one line) otherwise, so that nothing is computed for an output that cannot be kept."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".heol-usv-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise ConfigError(f"{what} {path}: cannot write there ({exc.strerror})") from None
    return path


def writable_file(path: Path, what: str = "--out") -> Path:
    """`path`'s folder checked with `writable_output`; the file itself not made."""
    writable_output(Path(path).parent or Path("."), what)
    if Path(path).is_dir():
        raise ConfigError(f"{what} {path}: is a folder, expected a file")
    return Path(path)


class ParamsFileLoader(yaml.SafeLoader):
    """Safe YAML, plus the `!!python/tuple` tag that launch_ros writes for list
    parameters into the params files it hands a node (rcl reads those as lists)."""


ParamsFileLoader.add_constructor(
    "tag:yaml.org,2002:python/tuple",
    lambda loader, node: loader.construct_sequence(node, deep=True))


def load_params_file(stream: Any) -> Any:
    """A ROS 2 params file as rcl reads it (yaml.YAMLError if malformed)."""
    return yaml.load(stream, Loader=ParamsFileLoader)  # noqa: S506 - a safe loader

