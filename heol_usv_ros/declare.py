"""Parameter declarations without ROS: name, default, description with unit, range.

Core parameter dataclasses declare their fields with `declared(...)`; `params_of` turns
them into `Param` rows, which the nodes hand to rclpy (`nodes/runtime.declare_all`) and the
tables of doc/parameters.md are generated from (`tools/docs.py`), so neither needs the other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any


@dataclass(frozen=True)
class Param:
    """A parameter declaration: name, default, description with unit, and range."""

    name: str
    default: Any
    description: str
    lo: float | None = None
    hi: float | None = None
    read_only: bool = False


def declared(default: Any, description: str, lo: float | None = None,
             hi: float | None = None) -> Any:
    """A dataclass field that is also a node parameter (description with its unit)."""
    return field(default=default, metadata={"description": description, "lo": lo, "hi": hi})


def params_of(cls: type, **defaults: Any) -> tuple[Param, ...]:
    """The declared fields of a parameter dataclass, in order; `defaults` replace some."""
    out = []
    for f in fields(cls):
        if "description" not in f.metadata:
            continue
        out.append(Param(f.name, defaults.get(f.name, f.default), f.metadata["description"],
                         f.metadata["lo"], f.metadata["hi"]))
    return tuple(out)


def range_problem(name: str, value: Any, lo: float | None, hi: float | None) -> str | None:
    """Why a number is outside its declared range [lo, hi] (one line), or None: the one
    reason the scenario loader and the nodes both give."""
    if (lo is None and hi is None) or isinstance(value, bool) \
            or not isinstance(value, (int, float)):
        return None
    low = -math.inf if lo is None else lo
    high = math.inf if hi is None else hi
    if math.isnan(value) or not low <= value <= high:
        return f"{name}: {value!r} is outside its declared range [{low:g}, {high:g}]"
    return None


def declared_range_problem(cls: type, name: str, value: Any) -> str | None:
    """`range_problem` for field `name` of a parameter dataclass (None if undeclared)."""
    meta = cls.__dataclass_fields__[name].metadata if name in cls.__dataclass_fields__ else {}
    if "description" not in meta:
        return None
    return range_problem(name, value, meta["lo"], meta["hi"])


INF = math.inf

#: [N, N·m] The upper end of every declared force and moment range, and what a controller
#: is told for a vessel that declares no limit (SPEC's reduced-parameter models): finite,
#: so that a node never takes "no limit" for an answer, and so far above any boat this
#: package steers that it never binds (S1 and S2 run as with no limit, to the bit).
NO_LIMIT = 1e7


def declares_limit(value: float) -> bool:
    """Whether a force or moment limit [N, N·m] is one the vessel declared (below
    NO_LIMIT, what a controller is told for none)."""
    return abs(value) < NO_LIMIT
