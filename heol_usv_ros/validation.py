"""Checked reading of configuration mappings: every error names the offending key."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from heol_usv_ros.declare import range_problem


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type or out of range.

    The message is one line and starts with the dotted key, e.g. ``vessel.beta_u: ...``.
    """


def section(data: Any, key: str) -> Mapping[str, Any]:
    """The mapping `data`, or a ConfigError naming `key` when it is not one."""
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"{key}: expected a mapping, got {type(data).__name__}")
    return data


def reject_unknown(data: Mapping[str, Any], allowed: set[str], prefix: str) -> None:
    """Raise on the first key of `data` that is not in `allowed`."""
    for k in data:
        if k not in allowed:
            options = ", ".join(sorted(allowed))
            raise ConfigError(f"{prefix}{k}: unknown key (expected one of: {options})")


def number(
    data: Mapping[str, Any],
    key: str,
    prefix: str = "",
    default: float | None = None,
    lo: float = -math.inf,
    hi: float = math.inf,
    lo_open: bool = False,
) -> float:
    """A finite float from data[key], within [lo, hi] (or (lo, hi] if lo_open)."""
    name = prefix + key
    if key not in data:
        if default is None:
            raise ConfigError(f"{name}: required key is missing")
        return float(default)
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name}: expected a number, got {value!r}")
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not (math.isinf(lo) or math.isinf(hi))):
        raise ConfigError(f"{name}: expected a finite number, got {value!r}")
    if value < lo or value > hi or (lo_open and value == lo):
        left = "(" if lo_open else "["
        raise ConfigError(f"{name}: {value!r} is outside {left}{lo}, {hi}]")
    return value


def vector2(data: Mapping[str, Any], key: str, prefix: str = "", default=None) -> complex:
    """A planar vector [x, y] from data[key], returned as x + iy."""
    name = prefix + key
    if key not in data:
        if default is None:
            raise ConfigError(f"{name}: required key is missing")
        return complex(default)
    value = data[key]
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 2
        or any(isinstance(c, bool) or not isinstance(c, (int, float)) for c in value)
        or not all(math.isfinite(c) for c in value)
    ):
        raise ConfigError(f"{name}: expected a pair of finite numbers [x, y], got {value!r}")
    return complex(float(value[0]), float(value[1]))


def dataclass_from_dict(base: Any, data: Mapping[str, Any], prefix: str,
                        choices: Mapping[str, tuple[str, ...]]) -> Any:
    """A copy of the parameter dataclass `base` with the keys of `data` (numbers, or one of
    `choices[key]`), checked by its `validated()`; ConfigError names the key."""
    from dataclasses import fields, replace

    from heol_usv_ros.declare import declared_range_problem

    reject_unknown(data, {f.name for f in fields(base)}, prefix)
    values = {key: choice(data, key, choices[key], prefix) if key in choices
              else number(data, key, prefix) for key in data}
    for key, value in values.items():  # the ranges the nodes declare, the same reason
        problem = declared_range_problem(type(base), key, value)
        if problem is not None:
            raise ConfigError(prefix + problem)
    try:
        return replace(base, **values).validated()
    except ConfigError as exc:
        raise ConfigError(prefix + str(exc)) from None


def choice(data: Mapping[str, Any], key: str, options: tuple[str, ...], prefix: str = "",
           default: str | None = None) -> str:
    """One of `options` from data[key]."""
    name = prefix + key
    if key not in data:
        if default is None:
            raise ConfigError(f"{name}: required key is missing")
        return default
    value = data[key]
    if value not in options:
        raise ConfigError(f"{name}: {value!r} is not one of {', '.join(options)}")
    return value


def require_declared(params: Any) -> None:
    """ConfigError naming the first declared field of a parameter dataclass (`declared`)
    that is not a number where its default is one, or is outside its declared range
    [lo, hi]: the range declared once is the one the nodes' descriptors, the scenario
    loader, the docs and the core all hold (each `validated()` adds only what a range
    cannot say: a Hurwitz polynomial, a choice, a pair that goes together)."""
    for f in fields(params):
        meta = f.metadata
        if "description" not in meta:
            continue
        value = getattr(params, f.name)
        if isinstance(f.default, (int, float)) and not isinstance(f.default, bool) and (
                isinstance(value, bool) or not isinstance(value, (int, float))
                or math.isnan(value)):
            raise ConfigError(f"{f.name}: expected a number, got {value!r}")
        problem = range_problem(f.name, value, meta["lo"], meta["hi"])
        if problem is not None:
            raise ConfigError(problem)
