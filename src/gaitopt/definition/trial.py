"""One trial's definition: which robot walks, in which world, how far, scored how.

A :class:`TrialDefinition` is what a configuration's ``[configuration.trial]`` table
parses into, what the simulation runs from (``gaitopt.sim.trial.run_trial``) and, as
:meth:`TrialDefinition.identity`, what a stored run is identified by. Every default of
a trial lives here. A trial is a pure function of (gait parameters, definition, seed).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from gaitopt import limits
from gaitopt.definition import objective as objectives
from gaitopt.definition import robot as robots
from gaitopt.definition import world as worlds
from gaitopt.fitness import V_MAX_MPS
from gaitopt.physics import LEGACY_PHYSICS_STEPS_PER_TICK, PHYSICS_STEPS_PER_TICK

D_EXP_M = 4.5
"""The experimental distance of the paper's simulation (m)."""


@dataclass(frozen=True)
class TrialDefinition:
    """What a trial is, apart from the gait parameters and the seed.

    Attributes:
        robot: the robot that walks (a robot of ``gaitopt.robots``, its overrides).
        world: sizes of the random disturbances (``world.NONE``: a deterministic trial).
        objective: what scores the walk (Sec. VI's fitness by default).
        d_exp_m: the experimental distance; the walk ends when the trunk is this far
            from its start (4.5 m in the paper's simulation, 3 m on the real robot).
        time_limit_s: a trial that has neither reached d_exp nor fallen ends here.
        gyro_feedback, phase_reset: Sec. V's mechanisms on or off.
        step_feedback: the step adjustment beyond Sec. V on or off (its gains are the
            gait parameters ``k_step_p`` and ``k_step_r``).
        fall_tilt_rad, fall_height_fraction: a fall is a trunk tilted more than this,
            or a pelvis below this fraction of its standing height.
        top_speed_window_s: the window over which the top (steady) speed is measured.
        physics_steps_per_tick: physics steps per control tick (3: a 4.016 ms timestep
            on Jupp; 6: the 2.008 ms model of runs stored before the setting existed;
            docs/robot.md says how the default was chosen).
    """

    robot: robots.RobotChoice = robots.NOMINAL
    world: worlds.World = worlds.NOMINAL
    objective: objectives.ObjectiveSpec = objectives.NOMINAL
    d_exp_m: float = D_EXP_M
    time_limit_s: float = 60.0
    gyro_feedback: bool = True
    phase_reset: bool = True
    step_feedback: bool = False
    fall_tilt_rad: float = 1.0
    fall_height_fraction: float = 0.6
    top_speed_window_s: float = 2.0
    physics_steps_per_tick: int = PHYSICS_STEPS_PER_TICK

    @cached_property
    def scorer(self) -> objectives.Objective:
        """The built objective (ValueError for a bad one: :meth:`problems` says why)."""
        return self.objective.build()

    @property
    def v_max_mps(self) -> float:
        """The normalising speed of Sec. VI's fitness, if the objective has one."""
        return float(getattr(self.scorer, "v_max_mps", V_MAX_MPS))

    @property
    def disturbances(self) -> bool:
        """Whether anything is drawn at random (False: the world is ``NONE``)."""
        return self.world != worlds.NONE

    def score(self, walks: Any) -> float:
        """The fitness of one evaluation's walks (``walks``: a sequence of outcomes)."""
        return self.scorer.score(walks, self.d_exp_m)

    def problems(self) -> list[str]:
        """Why this definition cannot be run, one phrase each (empty: it can)."""
        out = []
        for name, allowed in RANGES.items():
            why = allowed.problem(getattr(self, name))
            if why is not None:
                out.append(f"{name} {why}")
        for name in ("fall_tilt_rad", "fall_height_fraction", "top_speed_window_s"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                out.append(f"{name} must be a number, got {value!r}")
            elif not math.isfinite(value) or value <= 0:
                out.append(f"{name} must be a finite number above 0, got {value!r}")
        out += [f"world.{p}" for p in self.world.problems()]
        for label, check in (
            ("robot", self.robot.description),
            ("objective", self.objective.build),
        ):
            try:
                check()
            except ValueError as exc:
                out.append(f"{label}: {exc}")
        return out

    def identity(self) -> dict[str, Any]:
        """JSON values of every field: what makes two trials' definitions the same."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            out[f.name] = value.as_dict() if hasattr(value, "as_dict") else value
        return out

    def replace(self, **changes: Any) -> TrialDefinition:
        """A copy with ``changes`` applied (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)


RANGES = {
    "d_exp_m": limits.D_EXP_M,
    "time_limit_s": limits.TIME_LIMIT_S,
    "physics_steps_per_tick": limits.PHYSICS_STEPS_PER_TICK,
}
"""The fields with a range of their own (``gaitopt.limits``)."""

PHYSICS_KEY = "physics_steps_per_tick"
SCALAR_FIELDS = {
    f.name: f.type
    for f in dataclasses.fields(TrialDefinition)
    if f.name not in ("robot", "world", "objective")
}
"""The plain fields of a definition by name, with their types (as strings)."""


def definition_from_dict(values: Mapping[str, Any]) -> TrialDefinition:
    """A definition from its identity (:meth:`TrialDefinition.identity`).

    Missing fields keep their defaults. Raises ValueError (or KeyError, TypeError) for
    values that are not a definition's.
    """
    changes: dict[str, Any] = {}
    for key, value in values.items():
        if key == "robot":
            changes[key] = robots.robot_from_dict(value)
        elif key == "world":
            changes[key] = worlds.world_from_dict(value, worlds.NOMINAL)
        elif key == "objective":
            changes[key] = objectives.objective_from_dict(value)
        elif key in SCALAR_FIELDS:
            kind = SCALAR_FIELDS[key]
            changes[key] = (
                bool(value) if kind == "bool" else int(value) if kind == "int" else float(value)
            )
        else:
            raise ValueError(f"unknown trial field {key!r}")
    return TrialDefinition(**changes)


ADDED_SINCE = {"step_feedback": False}
"""Fields added to the definition after it was first stored, with the value that
stored runs had (the step adjustment did not exist, so it was off)."""


def upgrade_trial_identity(trial: Mapping[str, Any], *, simulated: bool = True) -> dict[str, Any]:
    """A stored run's trial entry in today's form (a no-op for one stored in it).

    Runs stored before the trial definition kept ``disturbances`` as a switch (the
    sizes were the nominal world's, which they still are) and every other setting in
    ``extra``; their robot was Jupp as built and their objective Sec. VI's fitness
    (with ``extra``'s ``v_max_mps`` if it had one). Runs stored before
    ``physics_steps_per_tick`` existed were simulated with 6 steps per tick; a robot
    run (``simulated`` False) gets none.
    """
    if "world" in trial:  # today's form, perhaps from before a field existed
        return {**ADDED_SINCE, **trial}
    if "extra" not in trial:
        return dict(trial)
    extra = dict(trial.get("extra", ()))
    objective = objectives.NOMINAL
    if "v_max_mps" in extra:
        objective = objectives.ObjectiveSpec("walk", (("v_max_mps", extra.pop("v_max_mps")),))
    world = worlds.NOMINAL if trial.get("disturbances", True) else worlds.NONE
    upgraded = TrialDefinition(
        world=world, objective=objective, d_exp_m=float(trial["d_exp_m"])
    ).identity()
    upgraded.update(
        gyro_feedback=bool(trial["gyro_feedback"]), phase_reset=bool(trial["phase_reset"])
    )
    for key, value in extra.items():
        if key not in SCALAR_FIELDS:
            raise ValueError(f"unknown trial setting {key!r} in a stored run")
        upgraded[key] = value
    if simulated:
        upgraded[PHYSICS_KEY] = trial.get(PHYSICS_KEY, LEGACY_PHYSICS_STEPS_PER_TICK)
    else:
        upgraded.pop(PHYSICS_KEY)
    return upgraded


def changes(trial: Mapping[str, Any]) -> list[str]:
    """What a stored trial entry (an identity's ``trial``) sets otherwise than the
    default definition, in words: ``robot jupp: trunk_payload_kg 0.1 (0)``,
    ``world: push_force_max_n 3 (1.5)``, ``d_exp_m 3 (4.5)``. Empty: the default trial.
    """
    default = TrialDefinition().identity()
    out = []
    for key, value in trial.items():
        base = default.get(key)
        if value == base or key not in default:
            continue
        if key == "robot":
            pairs = ", ".join(f"{k} {v:g}" for k, v in value.get("overrides", []))
            source = f" (file {value['file']})" if value.get("file") else ""
            out.append(f"robot {value.get('name')}{source}" + (f": {pairs}" if pairs else ""))
        elif key == "objective":
            pairs = ", ".join(f"{k} {v}" for k, v in value.get("settings", []))
            out.append(f"objective {value.get('name')}" + (f": {pairs}" if pairs else ""))
        elif key == "world":
            if value == worlds.NONE.as_dict():
                out.append("no disturbances")
                continue
            moved = [
                f"{k} {_text(v)} ({_text(base.get(k))})"
                for k, v in value.items()
                if v != base.get(k)
            ]
            out.append("world: " + ", ".join(moved))
        else:
            out.append(f"{key} {_text(value)} ({_text(base)})")
    return out


def _text(value: Any) -> str:
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)
