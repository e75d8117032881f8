"""Trial functions: (normalised x, seed) -> outcome dict, run on any worker.

Every objective is a small frozen dataclass, picklable, whose call is a pure
function of its fields, ``x`` and ``seed``. The outcome dict has at least
``fitness``; the robot's also has distance, time, fall, reason and speeds
(``gaitopt.sim.trial.TrialOutcome.as_dict``). The engine treats all objectives
alike, so synthetic problems (fast, for tests), the simulated robot and later a
real robot share one code path.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from gaitopt import params as gait_params
from gaitopt.definition.trial import TrialDefinition
from gaitopt.experiments.config import ConfigError, Configuration, Settings
from gaitopt.space import ParameterSpace


class Objective(Protocol):
    """What the engine runs for one trial."""

    n_dims: int

    def __call__(self, x: Sequence[float], seed: int) -> dict[str, Any]: ...

    def physical(self, x: Sequence[float]) -> dict[str, float] | None: ...

    def check(self) -> None: ...


@dataclass(frozen=True)
class RobotObjective:
    """One walking trial of the simulated robot (``gaitopt.sim.trial.run_trial``).

    Attributes:
        parameter_set: names of the parameters x holds, in order.
        base: the full gait the other parameters keep (physical units).
        trial: the trial's definition (robot, world, objective, limits).
        space: a declared space of Table I's parameters (its own ranges, log scales
            and fixed values) that maps x instead of Table I's ranges; None: Table I.
    """

    parameter_set: tuple[str, ...]
    base: gait_params.GaitParams
    trial: TrialDefinition
    space: ParameterSpace | None = None

    @property
    def n_dims(self) -> int:
        return len(self.parameter_set)

    def gait(self, x: Sequence[float]) -> gait_params.GaitParams:
        if self.space is not None:
            return self.space.gait(self.space.values(x), self.base)
        pset = gait_params.ParameterSet(
            "searched", self.parameter_set, _scale(self.trial.robot.gait_scale())
        )
        return pset.to_physical(np.clip(np.asarray(x, dtype=float), 0.0, 1.0), self.base)

    def physical(self, x: Sequence[float]) -> dict[str, float]:
        return self.gait(x).as_dict()

    def settings(self) -> TrialDefinition:
        """The trial's definition."""
        return self.trial

    def check(self) -> None:
        """Raise ConfigError if the simulator is missing or the definition cannot run."""
        try:
            import gaitopt.sim.trial  # noqa: F401
        except ImportError as exc:
            raise ConfigError(f"the simulated robot is not available: {exc}") from None
        problems = self.trial.problems()
        if problems:
            raise ConfigError(f"trial: {problems[0]}")
        from gaitopt.sim.robot_check import stand_problem

        why = stand_problem(self.trial.robot)  # a team's robot that cannot stand
        if why is not None:
            raise ConfigError(f"trial: {why}")

    def __call__(self, x: Sequence[float], seed: int) -> dict[str, Any]:
        from gaitopt.sim.trial import run_trial

        outcome = run_trial(self.gait(x), self.trial, int(seed))
        return dict(outcome.as_dict())


@dataclass(frozen=True)
class SyntheticObjective:
    """A noisy synthetic problem of ``gaitopt.optim.problems`` on [0, 1]^n_dims.

    ``settings`` override fields of the problem's dataclass (e.g. ``noise_sd``).
    """

    name: str
    n_dims: int
    settings: Settings = ()

    def _problem(self) -> Any:
        from gaitopt.optim import problems

        problem = problems.make_problem(self.name, self.n_dims)
        return dataclasses.replace(problem, **dict(self.settings)) if self.settings else problem

    def physical(self, x: Sequence[float]) -> None:
        return None

    def start(self) -> np.ndarray:
        return np.asarray(self._problem().x_init, dtype=float)

    def check(self) -> None:
        try:
            self._problem()
        except ImportError as exc:
            raise ConfigError(f"synthetic problems are not available: {exc}") from None
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(
                f"problem {self.name!r}: {exc.args[0] if exc.args else exc}"
            ) from None

    def __call__(self, x: Sequence[float], seed: int) -> dict[str, Any]:
        value = self._problem()(np.asarray(x, dtype=float), np.random.default_rng(seed))
        return {"fitness": float(value)}


def base_gait(config: Configuration) -> gait_params.GaitParams:
    """The hand-tuned gait with the configuration's ``base`` values applied.

    With a declared space (walkable by the simulated robot), the hand-tuned gait with
    the declared defaults and fixed values: the start of the search.
    """
    if config.space is not None:
        space = walkable_space(config)
        defaults = {p.name: p.default if p.searched else p.fixed for p in space.parameters}
        return gait_params.DEFAULTS.replace(**defaults)
    if config.problem is None:  # a robot's: the hand-tuned gait scaled to it
        scale = config.trial.robot.gait_scale()
        start = gait_params.scaled_defaults(scale)
        table = gait_params.scaled_parameters(scale)
        return gait_params.with_overrides(start, dict(config.base), table)
    return gait_params.with_overrides(gait_params.DEFAULTS, dict(config.base))


def _scale(scale: gait_params.GaitScale) -> gait_params.GaitScale | None:
    """None for Jupp's (Table I's ranges), else the robot's."""
    return None if scale.is_reference else scale


def walkable_space(config: Configuration) -> ParameterSpace:
    """The configuration's declared space, if the simulated robot can walk it.

    Raises:
        ConfigError: it declares parameters that are not those of the paper's gait
            (or not in its units and ranges); only the team's own robot runs them.
    """
    assert config.space is not None
    why = config.space.not_walkable()
    if why is not None:
        raise ConfigError(
            f"configuration {config.name!r}: the simulated robot walks only the paper's "
            f"gait, and {why}; run this configuration on your robot (gaitopt robot start "
            "NAME --config FILE, docs/real-robot.md)"
        )
    return config.space


def make_objective(config: Configuration) -> RobotObjective | SyntheticObjective:
    """The trial function a configuration asks for.

    Raises:
        ConfigError: a declared space the simulated robot cannot walk.
    """
    if config.problem is not None:
        p = config.problem
        return SyntheticObjective(p.name, p.n_dims, p.settings)
    trial = config.trial
    if config.space is not None:
        space = walkable_space(config)
        return RobotObjective(space.searched, gait_params.DEFAULTS, trial, space)
    return RobotObjective(config.parameter_set, base_gait(config), trial)


def start_vector(config: Configuration) -> np.ndarray | None:
    """x0 of the search: the hand-tuned gait in [0, 1]^N, or None (the optimiser's own).

    With a declared space: its declared defaults (``start = "defaults"``).
    """
    if config.space is not None:
        return config.space.start() if config.start == "defaults" else None
    if config.start != "hand-tuned":
        return None
    if config.problem is not None:
        p = config.problem
        return np.clip(SyntheticObjective(p.name, p.n_dims, p.settings).start(), 0.0, 1.0)
    scale = _scale(config.trial.robot.gait_scale())
    pset = gait_params.ParameterSet("searched", config.parameter_set, scale)
    return np.clip(pset.to_unit(base_gait(config)), 0.0, 1.0)
