"""One range per parameter (issue 37, configuration truth): the range a field declares
(`declared`, what the nodes' descriptors and doc/parameters.md show) is the one its
dataclass's `validated()` holds, at both ends, for every parameter dataclass of the core."""

from __future__ import annotations

import math
from dataclasses import fields, replace

import pytest

from heol_usv_ros.control.autopilot import AutopilotParams
from heol_usv_ros.control.guidance import GuidanceParams
from heol_usv_ros.control.laws import IpdParams, PdParams, PidParams
from heol_usv_ros.control.los import LosParams
from heol_usv_ros.mission.limits import MissionLimits
from heol_usv_ros.validation import ConfigError

CLASSES = (GuidanceParams, PdParams, IpdParams, PidParams, AutopilotParams, LosParams,
           MissionLimits)


def _ranged(cls):
    for f in fields(cls):
        meta = f.metadata
        if "description" in meta and isinstance(f.default, (int, float)) \
                and not isinstance(f.default, bool):
            yield f.name, meta["lo"], meta["hi"]


def _cases():
    for cls in CLASSES:
        for name, lo, hi in _ranged(cls):
            yield pytest.param(cls, name, lo, hi, id=f"{cls.__name__}.{name}")


def _outside(bound: float, direction: float) -> float:
    return bound + direction * max(1e-9, abs(bound) * 1e-6)


@pytest.mark.parametrize("cls, name, lo, hi", list(_cases()))
def test_the_declared_range_is_the_one_validated_holds(cls, name, lo, hi):
    base = cls().validated()  # the defaults are within their ranges
    values = [math.nan]
    if lo is not None and math.isfinite(lo):
        values.append(_outside(lo, -1.0))
    if hi is not None and math.isfinite(hi):
        values.append(_outside(hi, +1.0))
    for value in values:
        with pytest.raises(ConfigError, match=f"^{name}: "):
            replace(base, **{name: value}).validated()


def test_every_core_class_declares_ranges_for_its_numbers():
    # No numeric parameter without a range: what a range cannot say is in validated().
    for cls in CLASSES:
        assert list(_ranged(cls)), cls
        for name, lo, hi in _ranged(cls):
            assert lo is not None and hi is not None, f"{cls.__name__}.{name}"
