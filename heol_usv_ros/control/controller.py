"""A guidance configuration as scenarios and params files hold it (one flat mapping):
the law's name, the parameters every law shares and those of each law, so that a baseline
runs on the same file as HEOL."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from heol_usv_ros.control.guidance import FEEDFORWARDS, FlatnessGuidance, GuidanceParams
from heol_usv_ros.control.laws import LAW_NAMES, LAWS, law_params_from_dict, make_law
from heol_usv_ros.validation import ConfigError, choice, dataclass_from_dict, reject_unknown


@dataclass(frozen=True)
class ControllerConfig:
    law: str = "heol"
    guidance: GuidanceParams = GuidanceParams()
    law_params: Mapping[str, Any] = field(
        default_factory=lambda: {name: pcls() for name, (_, pcls) in LAWS.items()})

    def params_of(self, law: str | None = None) -> Any:
        """The parameter dataclass of `law` (default: the configured one)."""
        return self.law_params[law or self.law]

    def make(self, law: str | None = None) -> FlatnessGuidance:
        """A guidance object running `law` (default: the configured one)."""
        law = law or self.law
        return FlatnessGuidance(self.guidance, make_law(law, self.law_params[law],
                                                        self.guidance.period_s))

    def with_law(self, law: str) -> ControllerConfig:
        if law not in LAWS:
            raise ConfigError(f"law: {law!r} is not one of {', '.join(LAWS)}")
        return ControllerConfig(law, self.guidance, self.law_params).validated()

    def updated(self, **values: Any) -> ControllerConfig:
        """A copy with flat values changed (`law`, shared or any law's keys), validated."""
        return controller_from_dict(values, self, prefix="")

    def validated(self) -> ControllerConfig:
        self.guidance.validated()
        self.law_params[self.law].validated(self.guidance.period_s)
        return self

    def node_values(self, law: str | None = None) -> dict[str, Any]:
        """The flat parameters of a guidance node running `law`: shared ones, then the law's."""
        law = law or self.law
        own = self.law_params[law]
        out = {f.name: getattr(self.guidance, f.name) for f in fields(self.guidance)}
        out.update({f.name: getattr(own, f.name) for f in fields(own)})
        return out


def shared_keys() -> set[str]:
    return set(GuidanceParams.__dataclass_fields__)


def controller_keys() -> set[str]:
    """Every key a guidance configuration takes: `law`, the shared ones, every law's."""
    return {"law"} | shared_keys() | {k for _, p in LAWS.values()
                                      for k in p.__dataclass_fields__}


def controller_from_dict(data: Mapping[str, Any], base: ControllerConfig | None = None,
                         prefix: str = "controller.") -> ControllerConfig:
    """ControllerConfig from `{law, <shared keys>, <any law's keys>}`; absent keys keep
    `base`'s values. ConfigError names the first bad key."""
    base = base or ControllerConfig()
    reject_unknown(data, controller_keys(), prefix)
    law = choice(data, "law", LAW_NAMES, prefix, default=base.law)
    guidance = dataclass_from_dict(
        base.guidance, {k: v for k, v in data.items() if k in shared_keys()}, prefix,
        {"velocity_feedforward": FEEDFORWARDS})
    laws = {name: law_params_from_dict(name, data, base.law_params[name], prefix)
            for name in LAWS}
    try:
        return ControllerConfig(law, guidance, laws).validated()
    except ConfigError as exc:
        raise ConfigError(f"{prefix}{exc}") from None


def make_guidance(law: str = "heol", **values: Any) -> FlatnessGuidance:
    """A guidance object from flat parameters, as a params file gives them
    (`make_guidance("pid", Kp_pid=2.0, m_u=85.5)`); other keys keep their defaults."""
    return controller_from_dict({"law": law, **values}, prefix="").make()


def update_guidance(guidance: FlatnessGuidance, changes: Mapping[str, Any]) -> None:
    """Apply flat parameter changes (a node's parameter update) to `guidance`, all or none:
    shared ones in place, the law's through its `set_params` (the estimator window restarts
    only if its taps change); a new period rebuilds the law. ConfigError leaves it as it was."""
    from dataclasses import replace

    shared = {k: v for k, v in changes.items() if k in shared_keys()}
    own = {k: v for k, v in changes.items() if k in type(guidance.law.params).__dataclass_fields__}
    unknown = set(changes) - set(shared) - set(own)
    if unknown:
        raise ConfigError(f"{sorted(unknown)[0]}: not a parameter of law {guidance.law.name}")
    try:
        params = replace(guidance.params, **shared).validated()
        law_params = replace(guidance.law.params, **own).validated(params.period_s)
    except TypeError as exc:
        raise ConfigError(str(exc)) from None
    if params.period_s != guidance.params.period_s:
        guidance.set_params(params, make_law(guidance.law.name, law_params, params.period_s))
        return
    guidance.set_params(params)
    guidance.law.set_params(law_params)
