"""A whole episode end to end, what its batches allow, and trial cost against d_exp."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt.cputime import cpu_clock
from gaitopt.definition.trial import TrialDefinition
from gaitopt.sim.trial import run_trial, shared_robot

EPISODE_TRIALS = 1000
"""The paper's budget of one episode."""


def d_exp_growth(distances_m: Sequence[float], seeds: Sequence[int] = (0, 1)) -> dict[str, Any]:
    """CPU, wall and simulated time of the default gait's trials against ``d_exp``.

    Also a least-squares line ``cpu_s = a + b * d_exp_m`` over the trials that
    reached d_exp, for predicting other distances.
    """
    from gaitopt.params import DEFAULTS

    shared_robot()
    rows = []
    for d in distances_m:
        settings = TrialDefinition(d_exp_m=d, time_limit_s=max(60.0, 30.0 * d))
        for seed in seeds:
            start = cpu_clock()
            outcome = run_trial(DEFAULTS, settings, seed)
            cpu = cpu_clock() - start
            rows.append(
                {
                    "d_exp_m": d,
                    "seed": seed,
                    "reason": outcome.reason,
                    "sim_s": round(outcome.time_s, 2),
                    "cpu_s": round(cpu, 3),
                    "wall_s": round(outcome.wall_s, 3),
                    "realtime_factor": round(outcome.time_s / cpu, 1),
                }
            )
    reached = [r for r in rows if r["reason"] == "reached"]
    fit = None
    if len({r["d_exp_m"] for r in reached}) >= 2:
        b, a = np.polyfit([r["d_exp_m"] for r in reached], [r["cpu_s"] for r in reached], 1)
        fit = {"cpu_s_at_0_m": round(float(a), 3), "cpu_s_per_m": round(float(b), 3)}
    return {"trials": rows, "fit": fit}


def episode_wall_s(n_trials: int, workers: int | None = None) -> dict[str, Any]:
    """``gaitopt optimize --config pgrl2 --trials N`` in a fresh process, timed end to end.

    Interpreter start, model compilation, the worker pool, every trial and the
    SQLite store are all inside the time. The database is a temporary file.
    """
    with tempfile.TemporaryDirectory(prefix="gaitopt-bench-") as tmp:
        db = Path(tmp) / "episode.sqlite"
        command = [sys.executable, "-m", "gaitopt.cli", "optimize", "--config", "pgrl2"]
        command += ["--trials", str(n_trials), "--db", str(db), "--quiet", "--json"]
        if workers is not None:
            command += ["--workers", str(workers)]
        start = time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - start
        if done.returncode != 0:
            raise RuntimeError(f"the episode failed (exit {done.returncode}): {done.stderr}")
        result = json.loads(done.stdout)
        bound = episode_schedule_bound(db, result["run"], n_trials)
    return {
        "schedule_bound_efficiency": bound,
        "trials": n_trials,
        "workers": workers or os.cpu_count() or 1,
        "wall_s": round(wall, 1),
        "per_trial_s": round(wall / n_trials, 3),
        "extrapolated_1000_trials_s": round(wall * EPISODE_TRIALS / n_trials, 1),
        "best_mean_fitness": result["best"]["mean_fitness"],
    }


def episode_batches(config: Any, fitness: Sequence[float]) -> list[int]:
    """The batch sizes the episode's optimiser asked for, told ``fitness`` in order."""
    from gaitopt.experiments.engine import registry_optimizer

    optimizer = registry_optimizer(config, 0)
    sizes: list[int] = []
    told = 0
    while told < len(fitness):
        requests = optimizer.ask(len(fitness) - told)
        for k, request in enumerate(requests):
            optimizer.tell(request.id, fitness[told + k])
        sizes.append(len(requests))
        told += len(requests)
    return sizes


def makespan(durations: Sequence[float], batches: Sequence[int], workers: int) -> float:
    """Wall time of batches run one after another, each greedily on ``workers`` workers."""
    total, start = 0.0, 0
    for size in batches:
        free = [0.0] * workers
        for d in durations[start : start + size]:
            free[free.index(min(free))] += d
        total += max(free)
        start += size
    return total


def episode_schedule_bound(
    db: Path, run: str, n_trials: int, workers: Sequence[int] = (2, 4, 8)
) -> dict[int, float]:
    """The best parallel efficiency an episode's batches allow, per worker count.

    The optimiser waits for each batch (PGRL 2 asks for 1 to 10 trials at a time),
    so W workers idle while a batch has fewer than W trials left. With the stored
    trial durations and the optimiser's own batch sizes this is sum(durations) /
    (W * makespan): what a quiet machine with W free cores would reach at most.
    """
    from gaitopt.experiments import config as cfg
    from gaitopt.experiments.opening import open_store

    [reference] = cfg.resolve("pgrl2").configurations
    config = reference.with_overrides(budget_trials=n_trials, episodes=1)
    with open_store(db, create=False) as store:
        records = store.search_trials(run, 0)
    ordered = [records[i] for i in sorted(records)]
    durations = [r.duration_s for r in ordered]
    batches = episode_batches(config, [float(r.outcome["fitness"]) for r in ordered])
    total = sum(durations)
    return {w: round(total / (w * makespan(durations, batches, w)), 3) for w in workers}
