"""Families of robots and worlds that a robust objective draws each walk from.

A gait optimised on one model finds the edge of that model's stability; a real robot
is never the model. Domain randomisation walks every evaluation on a robot and in a
world drawn from a family around the model, so that the search is paid only for
gaits that work across it. A :class:`Family` gives, for some robot numbers and world
sizes, a uniform range; a walk's draw is a pure function of its seed.

The ranges are written in Jupp's numbers. On a team's robot (a description file) they
are taken in proportion to that robot, as ``gaitopt stress``'s ladder is: a payload as
the same share of its mass, servo torques and gains as the same share of its own
servos' (:func:`proportions`); gear play in degrees and the world's sizes as written.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from gaitopt.definition import world as worlds
from gaitopt.definition.robot import RobotChoice


@dataclass(frozen=True)
class Family:
    """Uniform ranges around the nominal robot and world.

    Attributes:
        name: as a configuration names it.
        robot: ``(field, low, high)`` of robot numbers (``gaitopt.robots`` names).
        world: ``(field, low, high)`` of world sizes; a range field's upper end is
            drawn with ``friction_high`` = ``(field + "_high", low, high)``.
        summary: one line for ``gaitopt configs`` and the docs.
    """

    name: str
    robot: tuple[tuple[str, float, float], ...]
    world: tuple[tuple[str, float, float], ...]
    summary: str

    def draw(
        self, base_robot: RobotChoice, base_world: worlds.World, seed: int
    ) -> tuple[RobotChoice, worlds.World]:
        """(robot, world) of one walk: each range drawn uniformly from ``seed``.

        The draw has its own stream (``(seed, 0xFA317)``), so the walk's own random
        draws (noise, pushes, servo spread) stay those of ``seed``. On a file robot
        each robot range is taken in proportion to it (:func:`proportions`).
        """
        rng = np.random.default_rng([int(seed), 0xFA317])
        overrides = dict(base_robot.overrides)
        share = proportions(base_robot.file, base_robot.sha256) if base_robot.file else {}
        for field, low, high in self.robot:
            if field in share:
                low, high = low * share[field], high * share[field]
            overrides[field] = float(rng.uniform(low, high))
        changes: dict[str, object] = {}
        for field, low, high in self.world:
            value = float(rng.uniform(low, high))
            if field.endswith("_low") or field.endswith("_high"):
                name, end = field.rsplit("_", 1)
                current = changes.get(name, getattr(base_world, name))
                pair = list(current)  # type: ignore[arg-type]
                pair[0 if end == "low" else 1] = value
                changes[name] = (min(pair), max(pair))
            else:
                changes[field] = value
        robot = replace(base_robot, overrides=tuple(sorted(overrides.items())))
        return robot, replace(base_world, **changes)


@functools.lru_cache(maxsize=16)
def proportions(file: str, sha256: str = "") -> dict[str, float]:
    """What a family's Jupp numbers are multiplied by on the robot of description
    ``file``: ``trunk_payload_kg`` by its mass over Jupp's 2.27 kg, each servo torque
    and gain by its own servos' number over Jupp's. Gear play (``*.backlash_rad``, an
    angle) is not scaled; a field missing here is taken as written.

    Raises:
        ValueError: a file that makes no robot (one line).
    """
    from gaitopt.robots import describe, describe_file, file_fields
    from gaitopt.robots.jupp import overridable_fields

    own, jupp = file_fields(file, sha256), overridable_fields()
    out = {"trunk_payload_kg": describe_file(file, sha256).mass_kg / describe().mass_kg}
    for field, value in own.items():
        servo_number = field.startswith(("leg_servo.", "arm_servo."))
        if servo_number and not field.endswith(".backlash_rad") and jupp.get(field):
            out[field] = value / jupp[field]
    return out


CARRY_OVER = Family(
    name="carry-over",
    robot=(
        ("trunk_payload_kg", 0.0, 0.12),
        ("leg_servo.stall_torque_nm", 1.5, 2.1),
        ("leg_servo.kp_nm_per_rad", 22.0, 32.0),
        ("leg_servo.backlash_rad", math.radians(0.8), math.radians(2.2)),
    ),
    world=(
        ("friction_range_low", 0.45, 0.65),
        ("push_force_max_n", 1.5, 3.5),
        ("push_rate_hz", 0.25, 0.6),
    ),
    summary=(
        "Jupp with up to 0.12 kg on the trunk, leg servos 25 % weaker to 5 % stronger and "
        "27 % softer to 7 % stiffer, 0.8 to 2.2 degrees of gear play, floor friction from "
        "0.45, pushes up to 1.5 to 3.5 N every 1.7 to 4 s: a little wider than the "
        "stress family a gait must survive (on a team's robot: in proportion to it)"
    ),
)
"""Wider than the conditions a gait is asked to survive (``gaitopt stress``'s ladder:
0.1 kg, 20 % weaker, 2 degrees, friction 0.5, 3 N every 2 s), so those lie inside."""

FAMILIES: dict[str, Family] = {CARRY_OVER.name: CARRY_OVER}
"""Every family by name."""
