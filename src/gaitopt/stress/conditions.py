"""The conditions a stress test walks a gait in: robot variants and worlds.

A :class:`Condition` is a robot (Jupp, or a team's robot of a description file, with
some numbers changed) in a world (the disturbance sizes). :func:`default_ladder` is
the ladder ``gaitopt stress`` walks without a family file: the fitness's own trial,
stronger pushes, and the robot variants a team's real robot differs by (on a file
robot: the same, in proportion to its own mass and servos). A family file declares
conditions of its own, listed or sampled (its robot numbers are those of the robot
the stress test walks: ``gaitopt stress --robot FILE``)::

    [[condition]]                       # one condition, as written
    name = "robot B"
    robot = { trunk_payload_kg = 0.1, "leg_servo.stall_torque_nm" = 1.6 }
    world = { push_force_max_n = 3.0, push_rate_hz = 0.5 }

    [[sampled]]                         # N conditions drawn uniformly from ranges
    name = "near B"
    samples = 5
    robot = { trunk_payload_kg = [0.0, 0.1], "leg_servo.backlash_rad" = [0.0175, 0.035] }
    world = { friction_range = [[0.5, 0.65], [0.8, 0.95]] }   # a range of a range: low, high

Sampled conditions are drawn from ``numpy.random.default_rng(seed)`` (the family
file's ``seed``, 0 by default), so a family is the same every time it is read.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt import inputs
from gaitopt.definition import world as worlds
from gaitopt.definition.robot import NOMINAL, RobotChoice, robot_from_dict, robot_variant
from gaitopt.definition.trial import TrialDefinition

FITNESS_PUSH_N = worlds.NOMINAL.push_force_max_n
"""The fitness's pushes: up to 1.5 N, on average every 4 s."""

GEAR_PLAY_2_DEG_RAD = math.radians(2.0)
WEAK_LEG_STALL_NM = 1.6
"""Leg servos 20 % weaker than Jupp's 2.0 N m."""
SOFT_LEG_KP = 24.0
"""Leg servos' position loop 20 % softer than Jupp's 30 N m / rad."""
PAYLOAD_KG = 0.1
"""On the trunk: 4.4 % of Jupp's 2.27 kg (a file robot's: the same share of its mass)."""
WEAKER = 0.8
SOFTER = 0.8
"""A file robot's variants: leg servos 20 % weaker and softer than its own."""


class FamilyError(ValueError):
    """A family file that cannot be used; the message names the file and the field."""


@dataclass(frozen=True)
class Condition:
    """A robot in a world, under a name shown in tables and plots.

    Attributes:
        name: e.g. ``pushes 2x``, ``robot B``.
        robot: the robot choice (Jupp or a file robot, with overrides).
        world: the disturbance sizes.
        push_factor: the pushes' size against the fitness's (for the plot's x axis).
    """

    name: str
    robot: RobotChoice = RobotChoice()
    world: worlds.World = worlds.NOMINAL

    @property
    def push_factor(self) -> float:
        return self.world.push_force_max_n / FITNESS_PUSH_N

    def definition(self, base: TrialDefinition) -> TrialDefinition:
        """``base`` with this condition's robot and world."""
        return base.replace(robot=self.robot, world=self.world)


def _pushes(factor: float) -> worlds.World:
    """Pushes ``factor`` times the fitness's force, every 2 s on average (the fitness's
    rate, doubled, beyond 1x)."""
    if factor == 1.0:
        return worlds.NOMINAL
    return replace(worlds.NOMINAL, push_force_max_n=FITNESS_PUSH_N * factor, push_rate_hz=0.5)


def _jupp(**overrides: float) -> RobotChoice:
    return RobotChoice("jupp", tuple(sorted(overrides.items())))


ROBOT_B = _jupp(
    trunk_payload_kg=0.1,
    **{
        "leg_servo.stall_torque_nm": WEAK_LEG_STALL_NM,
        "leg_servo.kp_nm_per_rad": SOFT_LEG_KP,
        "leg_servo.backlash_rad": GEAR_PLAY_2_DEG_RAD,
    },
)
"""A robot a little unlike the model, all at once: 0.1 kg more on the trunk, leg servos
20 % weaker and 20 % softer, 2 degrees of gear play (Jupp's: 1 degree)."""


def default_ladder(robot: RobotChoice = NOMINAL) -> tuple[Condition, ...]:
    """The conditions ``gaitopt stress`` walks without ``--family``, on ``robot``.

    On Jupp the variants are Jupp's overrides (:data:`ROBOT_B`); on a file robot the
    payload is the same share of its mass (0.1 kg of Jupp's 2.27), its leg servos are
    20 % weaker and softer than its own (the file's numbers, or Jupp's scaled), and
    its gear play is 2 degrees (a file robot has none).

    Raises:
        ValueError: a robot that cannot be built.
    """
    if not robot.file:
        payload, weak, b = (
            _jupp(trunk_payload_kg=PAYLOAD_KG),
            _jupp(**{"leg_servo.stall_torque_nm": WEAK_LEG_STALL_NM}),
            ROBOT_B,
        )
        play = _jupp(**{"leg_servo.backlash_rad": GEAR_PLAY_2_DEG_RAD})
        kg = PAYLOAD_KG
    else:
        from gaitopt.robots import describe, file_fields

        own = file_fields(robot.file, robot.sha256)
        kg = float(f"{PAYLOAD_KG * robot.description().mass_kg / describe().mass_kg:.2g}")
        weaker = {"leg_servo.stall_torque_nm": WEAKER * own["leg_servo.stall_torque_nm"]}
        softer = {"leg_servo.kp_nm_per_rad": SOFTER * own["leg_servo.kp_nm_per_rad"]}
        gear = {"leg_servo.backlash_rad": GEAR_PLAY_2_DEG_RAD}
        payload = robot_variant(robot, {"trunk_payload_kg": kg})
        weak = robot_variant(robot, weaker)
        play = robot_variant(robot, gear)
        b = robot_variant(robot, {"trunk_payload_kg": kg, **weaker, **softer, **gear})
    return (
        Condition("model", robot),
        Condition("pushes 2x", robot, _pushes(2.0)),
        Condition("pushes 3.3x", robot, _pushes(10.0 / 3.0)),
        Condition(f"payload {kg:g} kg", payload),
        Condition("servos 20% weaker", weak),
        Condition("gear play 2 deg", play),
        Condition("friction 0.5", robot, replace(worlds.NOMINAL, friction_range=(0.5, 0.5))),
        Condition("robot B", b),
        Condition("robot B, pushes 2x", b, _pushes(2.0)),
    )


_TOP_KEYS = {"description", "seed", "condition", "sampled"}
_CONDITION_KEYS = {"name", "robot", "world"}
_SAMPLED_KEYS = {"name", "samples", "robot", "world"}
MAX_CONDITIONS = 200


def load_family(path: Path | str, robot: RobotChoice = NOMINAL) -> tuple[Condition, ...]:
    """The conditions of a family file on ``robot`` (Jupp, or a file robot whose numbers
    its robot tables change). Raises FamilyError (one line, names the field)."""
    try:
        data = inputs.read_toml(path, "family file")
    except ValueError as exc:
        raise FamilyError(str(exc)) from None
    return parse_family(data, str(path), robot)


def parse_family(
    data: Mapping[str, Any], source: str, robot: RobotChoice = NOMINAL
) -> tuple[Condition, ...]:
    """Conditions from a parsed family file (``source`` names it in messages) on
    ``robot``."""
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise FamilyError(f"{source}: unknown field {unknown[0]!r}; known: {sorted(_TOP_KEYS)}")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise FamilyError(f"{source}: seed must be a whole number >= 0, got {seed!r}")
    rng = np.random.default_rng(seed)
    out: list[Condition] = []
    for i, table in enumerate(_tables(data, "condition", source)):
        where = f"{source}: condition {table.get('name', f'#{i + 1}')!r}"
        _known(table, _CONDITION_KEYS, where)
        out.append(_condition(_name(table, where), table, where, robot))
    for i, table in enumerate(_tables(data, "sampled", source)):
        where = f"{source}: sampled {table.get('name', f'#{i + 1}')!r}"
        _known(table, _SAMPLED_KEYS, where)
        name = _name(table, where)
        samples = table.get("samples", 1)
        if isinstance(samples, bool) or not isinstance(samples, int) or not 1 <= samples <= 100:
            raise FamilyError(f"{where}: samples must be a whole number in [1, 100]")
        for k in range(samples):
            drawn = {
                key: _draw(table.get(key, {}), f"{where}: {key}", rng) for key in ("robot", "world")
            }
            out.append(_condition(f"{name} {k + 1}", drawn, where, robot))
    if not out:
        raise FamilyError(f"{source}: declares no [[condition]] or [[sampled]] table")
    if len(out) > MAX_CONDITIONS:
        raise FamilyError(f"{source}: {len(out)} conditions, at most {MAX_CONDITIONS}")
    names = [c.name for c in out]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise FamilyError(f"{source}: condition name {twice[0]!r} used twice")
    return tuple(out)


def _tables(data: Mapping[str, Any], key: str, source: str) -> list[Mapping[str, Any]]:
    tables = data.get(key, [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise FamilyError(f"{source}: {key}: expected [[{key}]] tables")
    return tables


def _known(table: Mapping[str, Any], known: set[str], where: str) -> None:
    unknown = sorted(set(table) - known)
    if unknown:
        raise FamilyError(f"{where}: unknown field {unknown[0]!r}; known: {sorted(known)}")


def _name(table: Mapping[str, Any], where: str) -> str:
    name = table.get("name")
    if not isinstance(name, str) or not name.strip():
        raise FamilyError(f"{where}: needs a non-empty string 'name'")
    return name


def _condition(
    name: str, table: Mapping[str, Any], where: str, base: RobotChoice = NOMINAL
) -> Condition:
    robot, world = table.get("robot", {}), table.get("world", {})
    for key, value in (("robot", robot), ("world", world)):
        if not isinstance(value, Mapping):
            raise FamilyError(f"{where}: {key}: expected a table")
    try:
        if base.file:
            named = sorted(set(robot) & {"name", "file", "overrides"})
            if named:
                raise ValueError(
                    f"{named[0]!r}: the conditions walk robot {base.name} (--robot); "
                    "give only the numbers that differ"
                )
            choice = robot_variant(base, robot)
        else:
            choice = robot_from_dict({"name": "jupp", **robot})
    except ValueError as exc:
        raise FamilyError(f"{where}: robot: {exc}") from None
    try:
        sizes = worlds.world_from_dict(world)
    except ValueError as exc:
        raise FamilyError(f"{where}: world: {exc}") from None
    return Condition(name, choice, sizes)


def _draw(table: Any, where: str, rng: np.random.Generator) -> dict[str, Any]:
    """One value per field: a number as is, ``[low, high]`` uniform, a range of a range
    (``[[lo_low, lo_high], [hi_low, hi_high]]``) each end uniform (kept low <= high)."""
    if not isinstance(table, Mapping):
        raise FamilyError(f"{where}: expected a table")
    out: dict[str, Any] = {}
    for key, spec in sorted(table.items()):
        if key == "name":
            out[key] = spec
        elif _is_pair(spec) and all(_is_pair(s) for s in spec):
            low, high = (_uniform(s, f"{where}.{key}", rng) for s in spec)
            out[key] = [min(low, high), max(low, high)]
        elif _is_pair(spec):
            out[key] = _uniform(spec, f"{where}.{key}", rng)
        elif _is_number(spec):
            out[key] = float(spec)
        else:
            raise FamilyError(f"{where}.{key}: expected a number or [low, high], got {spec!r}")
    return out


def _uniform(pair: Any, where: str, rng: np.random.Generator) -> float:
    if not all(_is_number(v) and math.isfinite(v) for v in pair):
        raise FamilyError(f"{where}: expected finite numbers [low, high], got {pair!r}")
    low, high = float(pair[0]), float(pair[1])
    if low > high:
        raise FamilyError(f"{where}: low {low:g} is above high {high:g}")
    return float(rng.uniform(low, high))


def _is_pair(value: Any) -> bool:
    return isinstance(value, list) and len(value) == 2


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float)
