"""Which robot a trial walks: a robot of the registry and overrides of its numbers,
or a team's own robot from its description file."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from gaitopt.params import GaitScale, Parameter, scaled_parameters
from gaitopt.robots import DEFAULT_ROBOT, describe, describe_file, own
from gaitopt.robots.description import RobotDescription


@dataclass(frozen=True)
class RobotChoice:
    """A robot by name, with some of its numbers changed; or a description file.

    Attributes:
        name: a robot of ``gaitopt.robots.ROBOTS``, or a file robot's own name.
        overrides: ``(field, value)`` pairs sorted by field, in the description's
            units (``trunk_payload_kg``, ``leg_servo.stall_torque_nm``); a file robot's
            apply to the robot its file describes (``gaitopt.robots.own.OVERRIDE_FIELDS``).
        file: a team's robot description (TOML beside its MJCF; ``gaitopt.robots.own``),
            as the user gave its path; empty for a robot of the registry.
        sha256: the digest of that file and its model: an edited file is another
            robot, and a stored run's robot must still be its file's.
    """

    name: str = DEFAULT_ROBOT
    overrides: tuple[tuple[str, float], ...] = ()
    file: str = ""
    sha256: str = ""

    def description(self) -> RobotDescription:
        """The described robot. Raises ValueError for a bad name, override or file."""
        if self.file:
            return describe_file(self.file, self.sha256, self.overrides)
        return describe(self.name, self.overrides)

    def gait_scale(self) -> GaitScale:
        """How this robot's gait ranges differ from Table I's (computed once per choice).

        Raises ValueError as :meth:`description`."""
        scale = _SCALES.get(self)
        if scale is None:
            scale = _SCALES[self] = self.description().gait_scale()
        return scale

    def parameters(self) -> tuple[Parameter, ...]:
        """The gait parameters with ranges and defaults scaled to this robot."""
        return scaled_parameters(self.gait_scale())

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "overrides": [list(p) for p in self.overrides]}
        if self.file:
            out.update(file=self.file, sha256=self.sha256)
        return out


_SCALES: dict[RobotChoice, GaitScale] = {}

NOMINAL = RobotChoice()
"""Jupp as built: the robot of the paper's study."""


def robot_from_file(path: str) -> RobotChoice:
    """The choice of the description file ``path`` as it is now (its name and digest).

    Raises:
        ValueError: the file is no robot description (one line, names what to fix).
    """
    robot = own.read(path)
    choice = RobotChoice(robot.name, (), str(path), robot.digest)
    choice.description()
    return choice


def robot_variant(base: RobotChoice, overrides: Mapping[str, Any]) -> RobotChoice:
    """``base`` (a registry robot or a file robot) with ``overrides`` (field -> value)
    over its own; checked.

    Raises:
        ValueError: an unknown field, or a value that makes no robot (one line).
    """
    changes = dict(base.overrides)
    for key, value in overrides.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{key} must be a number, got {value!r}")
        changes[str(key)] = float(value)
    choice = RobotChoice(base.name, tuple(sorted(changes.items())), base.file, base.sha256)
    choice.description()
    return choice


def robot_from_dict(values: Mapping[str, Any]) -> RobotChoice:
    """A choice from ``{"name": ..., FIELD: value, ...}`` (a TOML table), from
    ``{"file": PATH, FIELD: value, ...}`` (a team's description file, some of its
    numbers changed), or from its stored form ``{"name": ..., "overrides": [[field,
    value], ...]}`` (with ``file`` and ``sha256`` for a file robot); checked.

    Raises:
        ValueError: an unknown robot or field, or a value that makes no robot.
    """
    if "file" in values:
        path = values["file"]
        if not isinstance(path, str) or not path:
            raise ValueError(f"file must be a path, got {path!r}")
        if "sha256" in values:  # a stored run's: its file must still be that robot
            extra = set(values) - {"name", "overrides", "file", "sha256"}
            if extra:
                raise ValueError(f"a stored file robot has no field {sorted(extra)[0]!r}")
            stored = RobotChoice(str(values.get("name", "")), (), path, str(values["sha256"]))
            return robot_variant(stored, dict(_pairs(values.get("overrides", []))))
        if "name" in values or "overrides" in values:
            raise ValueError("a robot file's name is in the file: give file = PATH and numbers")
        return robot_variant(
            robot_from_file(path), {k: v for k, v in values.items() if k != "file"}
        )
    name = values.get("name", DEFAULT_ROBOT)
    if not isinstance(name, str):
        raise ValueError(f"name must be a string, got {name!r}")
    if "overrides" in values:
        pairs = _pairs(values["overrides"])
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


def _pairs(stored: Any) -> list[tuple[str, Any]]:
    """``[[field, value], ...]`` as pairs (ValueError if it is not that)."""
    try:
        return [(str(k), v) for k, v in stored]
    except (TypeError, ValueError):
        raise ValueError(f"overrides must be [[field, value], ...], got {stored!r}") from None
