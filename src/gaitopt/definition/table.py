"""A configuration's ``[configuration.trial]`` table, parsed into a trial definition.

```toml
[configuration.trial]
d_exp_m = 4.5                 # every plain field of TrialDefinition, by name
disturbances = true           # false: the world NONE (a deterministic trial)
[configuration.trial.robot]   # a robot of gaitopt.robots and overrides of its numbers
name = "jupp"
trunk_payload_kg = 0.1
"leg_servo.stall_torque_nm" = 1.6
[configuration.trial.world]   # sizes of the disturbances (the nominal world's otherwise)
push_force_max_n = 3.0
friction_range = [0.5, 0.95]
[configuration.trial.objective]
name = "walk"                 # an objective of gaitopt.definition.objective.OBJECTIVES
v_max_mps = 0.5
```

Only data is read; every value is checked and a mistake raises ``ValueError`` whose
message names the field (``trial.world.push_force_max_n must ...``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from gaitopt.definition import objective as objectives
from gaitopt.definition import robot as robots
from gaitopt.definition import world as worlds
from gaitopt.definition.trial import PHYSICS_KEY, RANGES, SCALAR_FIELDS, TrialDefinition
from gaitopt.names import unknown as unknown_name

TABLES = ("robot", "world", "objective")
SWITCH = "disturbances"
"""``disturbances = false`` is the world NONE; true (the default) keeps the world table's."""


def definition_from_table(table: Mapping[str, Any], prefix: str = "trial") -> TrialDefinition:
    """The definition a ``[trial]`` table describes (defaults for what it leaves out).

    Raises:
        ValueError: an unknown field, a value of the wrong type or out of its range,
            a bad robot, world or objective; the message starts with ``prefix.FIELD``.
    """
    if not isinstance(table, Mapping):
        raise ValueError(f"{prefix}: expected a table")
    known = {*SCALAR_FIELDS, *TABLES, SWITCH}
    changes: dict[str, Any] = {}
    for key, value in table.items():
        where = f"{prefix}.{key}"
        if key not in known:
            raise ValueError(f"{prefix}: {unknown_name('field', key, sorted(known))}")
        if key in TABLES:
            if not isinstance(value, Mapping):
                raise ValueError(f"{where}: expected a table")
            changes[key] = _sub_table(key, value, where)
        elif key == SWITCH:
            if not isinstance(value, bool):
                raise ValueError(f"{where} must be true or false")
        else:
            changes[key] = _scalar(key, value, where)
    if table.get(SWITCH, True) is False:
        if "world" in table:
            raise ValueError(
                f"{prefix}: disturbances = false switches the world off; give either it "
                "or a [trial.world] table"
            )
        changes["world"] = worlds.NONE
    return TrialDefinition(**changes)


def _sub_table(key: str, value: Mapping[str, Any], where: str) -> Any:
    try:
        if key == "robot":
            if "overrides" in value:
                raise ValueError("give the robot's numbers as fields of the table")
            return robots.robot_from_dict(value)
        if key == "world":
            return worlds.world_from_dict(value)
        if "settings" in value:
            raise ValueError("give the objective's settings as fields of the table")
        return objectives.objective_from_dict(value)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def _scalar(key: str, value: Any, where: str) -> bool | int | float:
    kind = SCALAR_FIELDS[key]
    if kind == "bool":
        if not isinstance(value, bool):
            raise ValueError(f"{where} must be true or false")
        return value
    if key == PHYSICS_KEY and (
        isinstance(value, bool) or not isinstance(value, int) or RANGES[key].problem(value)
    ):
        raise ValueError(
            f"{where} must be a whole number of physics steps per control tick in "
            f"{RANGES[key].text()} (3: 4.016 ms, 6: 2.008 ms on Jupp), got {value!r}"
        )
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{where} must be a number, got {value!r}")
    if key in RANGES:
        why = RANGES[key].problem(value)
        if why is not None:
            raise ValueError(f"{where} {why}")
    elif not math.isfinite(value) or value <= 0:
        raise ValueError(f"{where} must be a finite number above 0, got {value!r}")
    if key == "fall_height_fraction" and value >= 1.0:
        raise ValueError(f"{where} must be below 1, got {value!r}")
    if kind == "int":
        return int(value)
    return float(value)


__all__ = ["PHYSICS_KEY", "definition_from_table"]
