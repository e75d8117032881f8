"""What a run gives: its re-evaluated distribution and its best individual."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from gaitopt.experiments.protocol import Summary, summarize
from gaitopt.experiments.records import Individual
from gaitopt.experiments.store import Store
from gaitopt.numbering import shown


@dataclass(frozen=True)
class RunResult:
    """The outcome of one run after the protocol.

    Attributes:
        run: the run's name in the store.
        summary: of the E*K*R re-evaluated fitness values (None before any).
        best: the individual with the highest mean over its re-evaluations.
        best_mean: that mean.
        best_samples: how many re-evaluations it rests on.
    """

    run: str
    summary: Summary | None
    best: Individual | None
    best_mean: float | None
    best_samples: int

    def as_dict(self) -> dict[str, object]:
        """For ``--json``: individual and episode numbered from 1 (``gaitopt.numbering``)."""
        best = None
        if self.best is not None:
            best = {
                "individual": shown(self.best.individual),
                "episode": shown(self.best.episode),
                "x": list(self.best.x),
                "params": self.best.params,
                "reeval_mean": self.best_mean,
                "reeval_samples": self.best_samples,
                "episode_mean": self.best.episode_mean,
            }
        return {
            "run": self.run,
            "summary": None if self.summary is None else self.summary.as_dict(),
            "best": best,
        }


def run_result(store: Store, run: str) -> RunResult:
    """Summarise the re-evaluations stored for ``run``."""
    reevals = store.reeval_fitness(run)
    by_individual: dict[int, list[float]] = defaultdict(list)
    for (individual, _rep), value in sorted(reevals.items()):
        by_individual[individual].append(value)
    individuals = {i.individual: i for i in store.individuals(run)}
    best, best_mean, best_n = None, None, 0
    for individual, values in sorted(by_individual.items()):
        mean = float(np.mean(values))
        if best_mean is None or mean > best_mean:
            best, best_mean, best_n = individuals.get(individual), mean, len(values)
    values = [v for _, v in sorted(reevals.items())]
    return RunResult(run, summarize(values), best, best_mean, best_n)
