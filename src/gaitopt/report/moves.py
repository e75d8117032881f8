"""Where the search moved each parameter: the best individual of each episode against
the start, in fractions of the parameter's range.

Sec. VIII-C asks which parameters are worth searching. The U tests of
:mod:`gaitopt.report.findings` answer with the fitness; this module shows what the
search did with each parameter. For every episode, its best individual (rank 1 of its
K, by its mean over its search trials: the protocol's own choice) minus the start
(the hand-tuned gait), both in the unit box of the run's parameter set (0 = the low
end of Table I's range, 1 = the high end), so that parameters of different units
compare. A parameter that every episode moves the same way matters to the fitness
near the start; one that the episodes leave near the start, in no common direction,
does not, or not enough for the search to find a direction in its budget.

Nothing here reads a database: ``gaitopt findings`` (cli) passes each run's stored
K best (:class:`gaitopt.experiments.records.Individual`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt import params as gait_params
from gaitopt.report import data as rdata


@dataclass(frozen=True)
class Move:
    """One parameter of one run: how far each episode's best individual lies from the
    start, in fractions of the parameter's range; shape (episodes,)."""

    parameter: str
    deltas: tuple[float, ...]

    @property
    def median(self) -> float:
        return float(np.median(self.deltas))

    @property
    def quartiles(self) -> tuple[float, float]:
        q1, q3 = np.percentile(self.deltas, [25, 75])
        return float(q1), float(q3)


def measurable(identity: Mapping[str, Any]) -> bool:
    """Whether a run searches Table I's parameters in their box (not a synthetic problem,
    not a declared space), so that :func:`run_moves` applies."""
    return (
        identity.get("problem") is None
        and identity.get("space") is None
        and bool(identity.get("parameter_set"))
    )


def run_moves(identity: Mapping[str, Any], best_x: Sequence[Sequence[float]]) -> list[Move]:
    """Each searched parameter's :class:`Move`, in the set's order.

    ``identity``: a run of Table I's parameters (``parameter_set``, ``base``);
    ``best_x``: each episode's best individual, shape (episodes, n_dims), in the set's
    unit box. Raises ValueError for a declared space (no Table I box) or a shape that
    does not fit the set.
    """
    if not measurable(identity):
        raise ValueError("a synthetic problem or a declared space has no Table I box")
    names = tuple(identity["parameter_set"])
    scale = rdata.gait_scale(dict(identity))  # a robot's own ranges, as its run searched them
    start = gait_params.ParameterSet("run", names, scale).to_unit(rdata.base_gait(dict(identity)))
    x = np.asarray(best_x, dtype=float).reshape(-1, len(names))
    return [Move(name, tuple(float(d) for d in x[:, k] - start[k])) for k, name in enumerate(names)]


def best_of_each_episode(individuals: Sequence[Any]) -> list[tuple[float, ...]]:
    """The rank-1 individual's vector of each episode, in episode order
    (``individuals``: :class:`gaitopt.experiments.records.Individual`)."""
    first = {i.episode: tuple(i.x) for i in individuals if i.rank == 0}
    return [first[e] for e in sorted(first)]


PER_TABLE = 5
"""The most parameter columns :func:`table` puts in one table (so that it fits a page)."""


def table(moves_by_run: Mapping[str, Sequence[Move]], per_table: int = PER_TABLE) -> str:
    """A row per run, a column per parameter any of them searched (Table I's order):
    the median move over the episodes and its quartiles; empty where a run does not
    search the parameter. The columns come in tables of at most ``per_table``, one
    after the other, each with a row per run. Then a line on how to read them."""
    if per_table < 1:
        raise ValueError(f"per_table must be at least 1, got {per_table}")
    searched = {m.parameter for moves in moves_by_run.values() for m in moves}
    columns = [p for p in gait_params.PARAMETERS if p.name in searched]
    tables = []
    for start in range(0, len(columns), per_table):
        chunk = columns[start : start + per_table]
        lines = [
            "| configuration | episodes | " + " | ".join(p.symbol for p in chunk) + " |",
            "|---|---|" + "---|" * len(chunk),
        ]
        for run, moves in moves_by_run.items():
            by_name = {m.parameter: m for m in moves}
            n = len(moves[0].deltas) if moves else 0
            cells = []
            for p in chunk:
                m = by_name.get(p.name)
                if m is None:
                    cells.append("")
                    continue
                q1, q3 = m.quartiles
                cells.append(f"{m.median:+.2f} [{q1:+.2f}, {q3:+.2f}]")
            lines.append(f"| {run} | {n} | " + " | ".join(cells) + " |")
        tables.append("\n".join(lines))
    tables.append(
        "Each episode's best individual (rank 1 of its K) minus the start (the hand-tuned "
        "gait), in fractions of the parameter's range in Table I; median [quartiles] over "
        "the episodes. Quartiles on one side of 0: the episodes move it the same way."
    )
    return "\n\n".join(tables)
