"""Which robot a trial walks: a robot of the registry and overrides of its numbers."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from gaitopt.robots import DEFAULT_ROBOT, describe
from gaitopt.robots.description import RobotDescription


@dataclass(frozen=True)
class RobotChoice:
    """A robot by name, with some of its numbers changed.

    Attributes:
        name: a robot of ``gaitopt.robots.ROBOTS``.
        overrides: ``(field, value)`` pairs sorted by field, in the description's
            units (``trunk_payload_kg``, ``leg_servo.stall_torque_nm``).
    """

    name: str = DEFAULT_ROBOT
    overrides: tuple[tuple[str, float], ...] = ()

    def description(self) -> RobotDescription:
        """The described robot. Raises ValueError for a bad name or override."""
        return describe(self.name, self.overrides)

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "overrides": [list(p) for p in self.overrides]}


NOMINAL = RobotChoice()
"""Jupp as built: the robot of the paper's study."""


def robot_from_dict(values: Mapping[str, Any]) -> RobotChoice:
    """A choice from ``{"name": ..., FIELD: value, ...}`` (a TOML table) or from its
    stored form ``{"name": ..., "overrides": [[field, value], ...]}``; checked.

    Raises:
        ValueError: an unknown robot or field, or a value that makes no robot.
    """
    name = values.get("name", DEFAULT_ROBOT)
    if not isinstance(name, str):
        raise ValueError(f"name must be a string, got {name!r}")
    if "overrides" in values:
        pairs = [(str(k), v) for k, v in values["overrides"]]
        if set(values) - {"name", "overrides"}:
            raise ValueError("give overrides as fields, or as 'overrides', not both")
    else:
        pairs = [(k, v) for k, v in values.items() if k != "name"]
    for key, value in pairs:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{key} must be a number, got {value!r}")
    choice = RobotChoice(name, tuple(sorted((k, float(v)) for k, v in pairs)))
    choice.description()
    return choice
