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
from gaitopt.names import unknown as unknown_name

Scalar = bool | int | float | str

NO_WALK_REASONS = ("invalid", "unstable")
"""Outcomes of a trial that produced no walk; they score 0, like a fall at the start."""


class WalkResult(Protocol):
    """What an objective reads of one walk (``gaitopt.sim.trial.TrialOutcome`` has it)."""

    distance_m: float
    time_s: float
    reason: str


class Objective(Protocol):
    """Plans the walks of one evaluation and scores them."""

    walks: int
    """Walks per evaluation."""

    def plan(self, definition: Any, seed: int) -> list[tuple[Any, int]]:
        """The (trial definition, seed) of each walk of the evaluation ``seed`` of a
        gait under ``definition``: a pure function of them."""
        ...

    def score(self, walks: Sequence[WalkResult], d_exp_m: float) -> float: ...


@dataclass(frozen=True)
class WalkFitness:
    """Sec. VI's f(d, v) of one walk: speed over v_max, +1 for reaching d_exp.

    Attributes:
        v_max_mps: the normalising speed (0.5 m/s, ``gaitopt.fitness``).
    """

    v_max_mps: float = V_MAX_MPS
    walks: int = 1

    def plan(self, definition: Any, seed: int) -> list[tuple[Any, int]]:
        return [(definition, seed)]

    def score(self, walks: Sequence[WalkResult], d_exp_m: float) -> float:
        (walk,) = walks
        if walk.reason in NO_WALK_REASONS or walk.time_s <= 0.0:
            return 0.0
        return fitness(walk.distance_m, walk.time_s, d_exp_m, self.v_max_mps)


@dataclass(frozen=True)
class RobustWalk(WalkFitness):
    """Sec. VI's f(d, v) of one walk on a robot and in a world drawn from a family.

    Domain randomisation: every evaluation walks a robot and a world drawn from the
    family (``gaitopt.definition.family``) by the evaluation's seed, over the
    definition's own robot and world, so the search is paid for gaits that work
    across the family, not on the edge of one model. One walk per evaluation: the
    budget is the same as the paper objective's.

    Attributes:
        family: a family of ``gaitopt.definition.family.FAMILIES``.
    """

    family: str = "carry-over"

    def plan(self, definition: Any, seed: int) -> list[tuple[Any, int]]:
        from gaitopt.definition.family import FAMILIES

        robot, world = FAMILIES[self.family].draw(definition.robot, definition.world, seed)
        return [(definition.replace(robot=robot, world=world), seed)]


def _v_max(settings: Mapping[str, Scalar]) -> float:
    v_max = settings.get("v_max_mps", V_MAX_MPS)
    if isinstance(v_max, bool) or not isinstance(v_max, int | float):
        raise ValueError(f"v_max_mps must be a number, got {v_max!r}")
    if not math.isfinite(v_max) or not 0.0 < v_max <= 10.0:
        raise ValueError(f"v_max_mps must be in (0, 10] m/s, got {v_max!r}")
    return float(v_max)


def _walk(settings: Mapping[str, Scalar]) -> WalkFitness:
    return WalkFitness(_v_max(settings))


def _robust(settings: Mapping[str, Scalar]) -> RobustWalk:
    from gaitopt.definition.family import FAMILIES

    family = settings.get("family", "carry-over")
    if family not in FAMILIES:
        raise ValueError(unknown_name("family", family, FAMILIES))
    return RobustWalk(_v_max(settings), family=str(family))


@dataclass(frozen=True)
class ObjectiveEntry:
    """One objective of the registry: its settings' names and how to build it."""

    build: Callable[[Mapping[str, Scalar]], Objective]
    settings: tuple[str, ...]
    summary: str


OBJECTIVES: dict[str, ObjectiveEntry] = {
    "walk": ObjectiveEntry(_walk, ("v_max_mps",), "Sec. VI's fitness of one walk, f(d, v)"),
    "robust": ObjectiveEntry(
        _robust,
        ("family", "v_max_mps"),
        "f(d, v) of one walk on a robot and in a world drawn from a family (domain randomisation)",
    ),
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
            raise ValueError(unknown_name("objective", self.name, OBJECTIVES))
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
