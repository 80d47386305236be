"""The one vocabulary of controller names, for every command, campaign file and launch
argument: what runs the guidance, and with which law.

| name | guidance | law (`law` parameter of the guidance node) |
|---|---|---|
| `heol` | flatness + iPD with F̂ (the scenario's own settings) | `heol` |
| `heol-riachy` | Riachy's variant of the iPD | `heol-riachy` |
| `flatness-pd` | flatness + PD, no estimate (baseline) | `pd` |
| `flatness-pid` | flatness + PID, triple pole at −1 (baseline) | `pid` |
| `los-pid` | line of sight + PID surge speed, PID heading loop (baseline) | – |

`pid` and `pd`, the names `heol-usv simulate --controller` took before, are accepted with a
deprecation line.
"""

from __future__ import annotations

import sys

from heol_usv_ros.validation import ConfigError

#: controller name -> the guidance law it runs (None: line of sight, not a flatness law).
CONTROLLERS: dict[str, str | None] = {"heol": "heol", "heol-riachy": "heol-riachy",
                                      "flatness-pd": "pd", "flatness-pid": "pid",
                                      "los-pid": None}
DEPRECATED = {"pid": "flatness-pid", "pd": "flatness-pd"}


def controller_name(name: str, what: str = "controller") -> str:
    """The controller `name` as the vocabulary spells it; a deprecated spelling is taken
    with one line on stderr; anything else is a ConfigError naming `what`."""
    if name in CONTROLLERS:
        return name
    if name in DEPRECATED:
        print(f"heol-usv: {what} '{name}' is deprecated, use '{DEPRECATED[name]}'",
              file=sys.stderr)
        return DEPRECATED[name]
    raise ConfigError(f"{what}: {name!r} is not one of {', '.join(CONTROLLERS)}")


def law_of(controller: str) -> str | None:
    """The guidance law of a controller (None for line of sight)."""
    return CONTROLLERS[controller]
