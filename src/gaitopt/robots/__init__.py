"""The robots gaitopt simulates, each described as the simulation drives it.

A configuration names its robot (``jupp``) and may override numbers of its
description (a payload on the trunk, weaker servos, more gear play): :func:`describe`
turns that choice into a :class:`~gaitopt.robots.description.RobotDescription`.
Nothing here imports MuJoCo.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from gaitopt.robots import jupp
from gaitopt.robots.description import RobotDescription

Overrides = tuple[tuple[str, float], ...]


@dataclass(frozen=True)
class RobotEntry:
    """One robot of the registry: how to build it and which numbers a user may set."""

    build: Callable[[Overrides], RobotDescription]
    fields: Callable[[], dict[str, float]]
    summary: str


def _jupp(overrides: Overrides) -> RobotDescription:
    return jupp.description(jupp.spec_with(overrides), overrides)


ROBOTS: dict[str, RobotEntry] = {
    "jupp": RobotEntry(
        _jupp, jupp.overridable_fields, "the paper's Jupp (0.60 m, 2.3 kg, 19 servos)"
    ),
}
"""Every robot by name."""

DEFAULT_ROBOT = "jupp"


def describe(name: str = DEFAULT_ROBOT, overrides: Overrides = ()) -> RobotDescription:
    """The robot ``name`` with ``overrides`` applied.

    Raises:
        ValueError: an unknown robot or a bad override; the message says which.
    """
    entry = ROBOTS.get(name)
    if entry is None:
        raise ValueError(f"unknown robot {name!r}; known: {', '.join(sorted(ROBOTS))}")
    return entry.build(tuple(overrides))


__all__ = ["DEFAULT_ROBOT", "ROBOTS", "RobotDescription", "describe"]
