"""What a system of FMUs is: its components (an FMU with start values) and the connections.

The description alone, below every master that runs one: the co-simulation masters of
:mod:`gear_fmu.systems.system`, the Model Exchange host of :mod:`gear_fmu.systems.me_host` and the SSP writer of
:mod:`gear_fmu.systems.ssp`. The names are importable from :mod:`gear_fmu.systems.system` too, where the user
guide documents them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Component", "Connection", "System"]


@dataclass(frozen=True)
class Component:
    """One FMU of a system, with the start values of its parameters (and inputs) by name."""

    name: str
    fmu: Path
    parameters: Mapping[str, float | int | bool] = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """source.output -> target.input (Real variables)."""

    source: str
    output: str
    target: str
    input: str


@dataclass(frozen=True)
class System:
    """FMU components and the connections between them."""

    name: str
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]

    def __post_init__(self):
        names = [c.name for c in self.components]
        if len(set(names)) != len(names):
            raise ValueError(f"system {self.name!r}: component names must be unique (got {names})")
        for c in self.connections:
            for end in (c.source, c.target):
                if end not in names:
                    raise ValueError(f"system {self.name!r}: connection {c} names an unknown component {end!r}")

    def component(self, name: str) -> Component:
        return next(c for c in self.components if c.name == name)
