"""``gaitopt experiment --dry-run``: what an experiment would cost, before it starts.

Calibration trials in this process, CPU time; no database is opened and no
worker is started.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt.bench.clock import cpu_clock


@dataclass(frozen=True)
class PlanEstimate:
    """What one run would cost: trials left to run and the seconds of one trial."""

    run: str
    trials: int
    trial_s: float
    sim_s: float

    @property
    def core_s(self) -> float:
        return self.trials * self.trial_s


def _calibration_key(objective: Any) -> Any:
    trial = getattr(objective, "trial", None)
    return (type(objective).__name__, trial) if trial is not None else objective


def estimate_plans(plans: Sequence[Any], *, calibration_trials: int = 2) -> list[PlanEstimate]:
    """Time ``calibration_trials`` trials of each plan's start gait in this process (CPU s).

    Every configuration is calibrated on the hand-tuned gait (a walking gait), also
    one whose search starts at random: a random gait falls within a second, the
    gaits the search then finds walk. Configurations with the same gait and trial
    settings share one calibration. Nothing is stored and no worker is started. An
    optimised gait walks faster than the start gait (shorter trials) and a falling
    one stops early: the estimate is that of trials as long as the start gait's,
    an upper bound for most searches.
    """
    from gaitopt.experiments.objectives import start_vector

    cache: dict[Any, tuple[float, float]] = {}
    out = []
    for plan in plans:
        objective = plan.objective
        # the hand-tuned start gait even for a search that starts at random: a random
        # gait falls within a second, the walking gaits the search finds do not
        x0 = start_vector(dataclasses.replace(plan.config, start="hand-tuned"))
        if x0 is None:
            x0 = np.full(objective.n_dims, 0.5)
        x = x0.tolist()
        # the start is the base gait itself (up to rounding): one calibration per base
        key = (_calibration_key(objective), getattr(objective, "base", None) or tuple(x))
        if key not in cache:
            walls, sims = [], []
            for seed in range(calibration_trials):
                start = cpu_clock()
                outcome = objective(x, seed)
                walls.append(cpu_clock() - start)
                sims.append(float(outcome.get("time_s", 0.0)))
            cache[key] = (float(np.mean(walls)), float(np.mean(sims)))
        trial_s, sim_s = cache[key]
        out.append(PlanEstimate(plan.run, plan.total_trials, trial_s, sim_s))
    return out


def format_estimate(estimates: Sequence[PlanEstimate], workers: int) -> str:
    """The dry run's table and total, for ``workers`` parallel processes."""
    cores = os.cpu_count() or 1
    parallel_trials = max(1, min(workers, cores))
    lines = [f"{'run':28s} {'trials':>8s} {'s/trial':>8s} {'sim s':>7s} {'core-h':>8s}"]
    for e in estimates:
        lines.append(
            f"{e.run:28s} {e.trials:8d} {e.trial_s:8.3f} {e.sim_s:7.1f} {e.core_s / 3600:8.2f}"
        )
    total_core_s = sum(e.core_s for e in estimates)
    total = sum(e.trials for e in estimates)
    wall = total_core_s / parallel_trials
    lines.append(
        f"total: {total} trials, {total_core_s / 3600:.2f} core-hours; "
        f"about {_duration(wall)} with {parallel_trials} worker(s) "
        f"on {cores} core(s) at ideal parallel efficiency"
    )
    lines.append(
        "(CPU time of calibration trials of the hand-tuned gait, in this process: "
        "trials as long as a walking gait's; falls are cheaper; trials already stored "
        "in the database are not subtracted; nothing was stored)"
    )
    return "\n".join(lines)


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"
