"""Objectives: what turns the walks of one evaluation into its fitness.

The simulation says what happened (distance, time, a fall); an objective scores it.
Objectives are chosen by name from :data:`OBJECTIVES`, like the optimisers, with
settings of their own. An objective may walk several times per evaluation
(:attr:`Objective.walks`); the budget stays counted in walks.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from gaitopt.fitness import V_MAX_MPS, fitness

Scalar = bool | int | float | str

NO_WALK_REASONS = ("invalid", "unstable")
"""Outcomes of a trial that produced no walk; they score 0, like a fall at the start."""


class WalkResult(Protocol):
    """What an objective reads of one walk (``gaitopt.sim.trial.TrialOutcome`` has it)."""

    distance_m: float
    time_s: float
    reason: str


class Objective(Protocol):
    """Scores the walks of one evaluation."""

    walks: int
    """Walks per evaluation."""

    def score(self, walks: Sequence[WalkResult], d_exp_m: float) -> float: ...


@dataclass(frozen=True)
class WalkFitness:
    """Sec. VI's f(d, v) of one walk: speed over v_max, +1 for reaching d_exp.

    Attributes:
        v_max_mps: the normalising speed (0.5 m/s, ``gaitopt.fitness``).
    """

    v_max_mps: float = V_MAX_MPS
    walks: int = 1

    def score(self, walks: Sequence[WalkResult], d_exp_m: float) -> float:
        (walk,) = walks
        if walk.reason in NO_WALK_REASONS or walk.time_s <= 0.0:
            return 0.0
        return fitness(walk.distance_m, walk.time_s, d_exp_m, self.v_max_mps)


def _walk(settings: Mapping[str, Scalar]) -> WalkFitness:
    v_max = settings.get("v_max_mps", V_MAX_MPS)
    if isinstance(v_max, bool) or not isinstance(v_max, int | float):
        raise ValueError(f"v_max_mps must be a number, got {v_max!r}")
    if not math.isfinite(v_max) or not 0.0 < v_max <= 10.0:
        raise ValueError(f"v_max_mps must be in (0, 10] m/s, got {v_max!r}")
    return WalkFitness(float(v_max))


@dataclass(frozen=True)
class ObjectiveEntry:
    """One objective of the registry: its settings' names and how to build it."""

    build: Callable[[Mapping[str, Scalar]], Objective]
    settings: tuple[str, ...]
    summary: str


OBJECTIVES: dict[str, ObjectiveEntry] = {
    "walk": ObjectiveEntry(_walk, ("v_max_mps",), "Sec. VI's fitness of one walk, f(d, v)"),
}
"""Every objective by name."""

DEFAULT_OBJECTIVE = "walk"


@dataclass(frozen=True)
class ObjectiveSpec:
    """An objective by name with its settings (sorted ``(name, value)`` pairs)."""

    name: str = DEFAULT_OBJECTIVE
    settings: tuple[tuple[str, Scalar], ...] = ()

    def build(self) -> Objective:
        """The objective. Raises ValueError for an unknown name or a bad setting."""
        entry = OBJECTIVES.get(self.name)
        if entry is None:
            raise ValueError(f"unknown objective {self.name!r}; known: {', '.join(OBJECTIVES)}")
        unknown = sorted(set(dict(self.settings)) - set(entry.settings))
        if unknown:
            known = ", ".join(entry.settings) or "none"
            raise ValueError(
                f"objective {self.name!r} has no setting {unknown[0]!r}; known: {known}"
            )
        return entry.build(dict(self.settings))

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "settings": [list(p) for p in self.settings]}


NOMINAL = ObjectiveSpec()
"""The paper's fitness with its v_max."""


def objective_from_dict(values: Mapping[str, Any]) -> ObjectiveSpec:
    """A spec from ``{"name": ..., SETTING: value}`` (a TOML table) or its stored form
    ``{"name": ..., "settings": [[k, v], ...]}``; checked (ValueError)."""
    name = values.get("name", DEFAULT_OBJECTIVE)
    if not isinstance(name, str):
        raise ValueError(f"name must be a string, got {name!r}")
    if "settings" in values and isinstance(values["settings"], list):
        pairs = [(str(k), v) for k, v in values["settings"]]
    else:
        pairs = [(k, v) for k, v in values.items() if k != "name"]
    for key, value in pairs:
        if not isinstance(value, bool | int | float | str):
            raise ValueError(f"{key} must be a number, a string or true/false")
    spec = ObjectiveSpec(name, tuple(sorted(pairs)))
    spec.build()
    return spec
