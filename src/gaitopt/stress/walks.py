"""Walk gaits over conditions on shared seeds, and summarise each (gait, condition) cell.

Every gait walks every condition with the same seeds (a paired comparison: the
k-th walk of two gaits in one condition meets the same pushes, servo spread and
floor). A walk is a pure function of (gait, trial definition, seed), so a stress
test is reproducible whatever the number of workers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, MutableMapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from gaitopt.definition.trial import TrialDefinition
from gaitopt.params import GaitParams
from gaitopt.stress.conditions import Condition

WILSON_Z_95 = 1.959963984540054
"""The standard normal's 97.5 % quantile: a two-sided 95 % interval."""


def wilson_interval(successes: int, n: int, z: float = WILSON_Z_95) -> tuple[float, float]:
    """Wilson's score interval for a binomial proportion, ``(low, high)`` in [0, 1].

    Args:
        successes: events counted (falls), 0 <= successes <= n.
        n: trials, > 0.
        z: the normal quantile of the interval's level (95 %: 1.96).
    """
    if n <= 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n and n > 0, got {successes} of {n}")
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class Gait:
    """A gait under a name: ``hand-tuned``, ``race-cma e3``.

    ``step_feedback``: it walks with the step adjustment on (a run that optimised its
    gains with it on), whatever the stress test's own setting.
    """

    name: str
    params: GaitParams
    step_feedback: bool = False


@dataclass(frozen=True)
class Walk:
    """One walk of a cell: its seed and what happened."""

    seed: int
    fell: bool
    reason: str
    distance_m: float
    time_s: float
    speed_mps: float
    fitness: float


@dataclass(frozen=True)
class Cell:
    """One gait in one condition.

    Attributes:
        gait, condition: their names.
        walks: one per seed, in seed order.
        falls: walks that fell (a simulation that blew up counts as a fall).
        falls_low, falls_high: Wilson's 95 % interval of the fall rate.
        median_speed_mps: median average speed over every walk (a fall's up to it).
        median_fitness: median fitness (the trial definition's objective).
    """

    gait: str
    condition: str
    walks: tuple[Walk, ...]

    @property
    def n(self) -> int:
        return len(self.walks)

    @property
    def falls(self) -> int:
        return sum(w.fell for w in self.walks)

    @property
    def falls_interval(self) -> tuple[float, float]:
        return wilson_interval(self.falls, self.n)

    @property
    def median_speed_mps(self) -> float:
        return float(np.median([w.speed_mps for w in self.walks]))

    @property
    def median_fitness(self) -> float:
        return float(np.median([w.fitness for w in self.walks]))

    def as_dict(self) -> dict[str, object]:
        low, high = self.falls_interval
        return {
            "gait": self.gait,
            "condition": self.condition,
            "walks": self.n,
            "falls": self.falls,
            "fall_rate_95": [low, high],
            "median_speed_mps": self.median_speed_mps,
            "median_fitness": self.median_fitness,
            "seeds": [w.seed for w in self.walks],
        }


class WalkStore(Protocol):
    """Walks kept across stress tests by key (:class:`gaitopt.stress.journal.Journal`)."""

    walks: MutableMapping[str, Walk]

    def add(self, key: str, walk: Walk) -> None: ...


def walk_key(params: GaitParams, definition: TrialDefinition, seed: int) -> str:
    """The SHA-256 (hex) of one walk's inputs: every parameter, the definition, the seed
    (hashed as the store hashes a run's identity)."""
    from gaitopt.experiments.archive import identity_hash

    inputs = {"params": params.as_dict(), "definition": definition.identity(), "seed": int(seed)}
    return identity_hash(inputs)


def _walk(task: tuple[GaitParams, TrialDefinition, int]) -> Walk:
    from gaitopt.sim.trial import run_trial

    params, definition, seed = task
    o = run_trial(params, definition, seed)
    fell = o.fell or o.reason == "unstable"
    return Walk(seed, fell, o.reason, o.distance_m, o.time_s, o.speed_mps, o.fitness)


def stress(
    gaits: Sequence[Gait],
    conditions: Sequence[Condition],
    seeds: Sequence[int],
    *,
    base: TrialDefinition = TrialDefinition(),
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    store: WalkStore | None = None,
) -> list[Cell]:
    """Walk every gait in every condition with every seed.

    Args:
        gaits: the gaits, all 13 parameters in physical units.
        conditions: robot and world of each condition.
        seeds: the walks' seeds, the same for every gait and condition.
        base: the trial apart from robot and world (distance, limits, objective).
        executor: where the walks run (None: here, one after the other).
        progress: called as ``progress(done, total)`` after each walk (walks the
            store already held count as done from the start).
        store: walks of earlier stress tests by :func:`walk_key`; only the others
            walk, and each is added to it as it finishes.

    Returns:
        One cell per (condition, gait), conditions outer, in the given orders.
    """
    tasks = [
        (gait.params, _definition(condition, gait, base), int(seed))
        for condition in conditions
        for gait in gaits
        for seed in seeds
    ]
    keys = [walk_key(*task) for task in tasks]
    known: MutableMapping[str, Walk] = store.walks if store is not None else {}
    todo = [k for k, key in enumerate(keys) if key not in known]
    done = len(tasks) - len(todo)
    if progress is not None and done:
        progress(done, len(tasks))
    mapper = executor.map if executor is not None else map
    new = mapper(_walk, [tasks[k] for k in todo], **({"chunksize": 4} if executor else {}))
    for k, walk in zip(todo, new, strict=True):
        if store is not None:
            store.add(keys[k], walk)  # into store.walks, which is `known`
        else:
            known[keys[k]] = walk
        done += 1
        if progress is not None:
            progress(done, len(tasks))
    walks = [known[key] for key in keys]
    cells = []
    n = len(seeds)
    k = 0
    for condition in conditions:
        for gait in gaits:
            cells.append(Cell(gait.name, condition.name, tuple(walks[k : k + n])))
            k += n
    return cells


def _definition(condition: Condition, gait: Gait, base: TrialDefinition) -> TrialDefinition:
    definition = condition.definition(base)
    return definition.replace(step_feedback=True) if gait.step_feedback else definition


def table(cells: Sequence[Cell], reference: str | None = None) -> str:
    """Falls (with Wilson's 95 % interval) and median speed per condition and gait, as
    aligned text; with ``reference`` (a gait's name) each speed also as a multiple of
    that gait's in the same condition."""
    gaits = list(dict.fromkeys(c.gait for c in cells))
    conditions = list(dict.fromkeys(c.condition for c in cells))
    by = {(c.condition, c.gait): c for c in cells}
    header = ["condition", *gaits]
    rows = [header]
    for condition in conditions:
        row = [condition]
        ref = by.get((condition, reference)) if reference else None
        for gait in gaits:
            c = by[(condition, gait)]
            low, high = c.falls_interval
            text = (
                f"{c.falls}/{c.n} fell [{100 * low:.0f}-{100 * high:.0f}%], "
                f"{100 * c.median_speed_mps:.1f} cm/s"
            )
            if ref is not None and gait != reference and ref.median_speed_mps > 0:
                text += f" ({c.median_speed_mps / ref.median_speed_mps:.2f}x)"
            row.append(text)
        rows.append(row)
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)) for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(line.rstrip() for line in lines)
