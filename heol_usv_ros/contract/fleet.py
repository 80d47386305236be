"""Fleet layout: the namespaces of N vessels and where each one's reference and start are."""

from __future__ import annotations

#: [m] between the starts (and references) of vessel i and vessel i+1 of a fleet.
VESSEL_SPACING = (60.0, 0.0)


def fleet_namespaces(n: int) -> list[str]:
    """[''] for one vessel (the root namespace), else usv1..usvN."""
    if n < 1:
        raise ValueError(f"a fleet has at least one vessel, got {n}")
    return [""] if n == 1 else [f"usv{i}" for i in range(1, n + 1)]


def vessel_offset(i: int, spacing: tuple[float, float] = VESSEL_SPACING) -> list[float]:
    """[dx, dy] [m] of vessel i (0-based) from the scenario's start and reference."""
    return [i * spacing[0], i * spacing[1]]


def topic_in(namespace: str, name: str) -> str:
    """The fully qualified name of a table topic for a vessel namespace ('' = root)."""
    if name.startswith("/"):
        return name
    ns = namespace.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"
