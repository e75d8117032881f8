"""Trials side by side in worker processes: efficiency, CPU cost and memory per worker."""

from __future__ import annotations

import dataclasses
import os
import resource
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt.bench.episode import makespan
from gaitopt.cputime import cpu_clock


@dataclass(frozen=True)
class MeasuredObjective:
    """A robot objective that also reports its worker's peak resident memory (kB)."""

    objective: Any

    @property
    def n_dims(self) -> int:
        return int(self.objective.n_dims)

    def __call__(self, x: Sequence[float], seed: int) -> dict[str, Any]:
        start = cpu_clock()
        outcome = self.objective(x, seed)
        outcome["worker_cpu_s"] = cpu_clock() - start
        outcome["worker_maxrss_kb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        outcome["worker_pid"] = os.getpid()
        return outcome


def episode_like_batch(
    n_trials: int, seed: int = 0, *, d_exp_m: float | None = None
) -> tuple[Any, list[list[float]]]:
    """PGRL 2's objective on P1 and ``n_trials`` vectors near the hand-tuned start.

    Perturbations of +-0.05 in [0, 1]^N, like an episode's first batches: some walk
    the 4.5 m, some fall early, as in an episode. ``d_exp_m`` overrides the
    configuration's distance (shorter trials for quick runs).
    """
    from gaitopt.experiments import config as cfg
    from gaitopt.experiments.objectives import make_objective, start_vector

    [config] = cfg.resolve("pgrl2").configurations
    if d_exp_m is not None:
        trial = dataclasses.replace(config.trial, d_exp_m=d_exp_m)
        config = dataclasses.replace(config, trial=trial)
    objective = make_objective(config)
    x0 = start_vector(config)
    assert x0 is not None
    rng = np.random.default_rng(seed)
    xs = [
        np.clip(x0 + rng.uniform(-0.05, 0.05, x0.size), 0.0, 1.0).tolist() for _ in range(n_trials)
    ]
    return objective, xs


def run_batch(objective: Any, xs: Sequence[Sequence[float]], workers: int) -> dict[str, Any]:
    """Run every vector once (seed = its index) on ``workers`` processes; time it."""
    from gaitopt.experiments.executors import ProcessExecutor

    measured = MeasuredObjective(objective)
    executor = ProcessExecutor(workers)
    try:
        # one throw-away trial per worker first: process start and imports are not timed
        for k in range(workers):
            executor.submit(("warm", k), measured, xs[0], 10_000 + k)
        while executor.pending():
            executor.wait()
        start = time.perf_counter()
        for i, x in enumerate(xs):
            executor.submit(i, measured, x, i)
        results = []
        while executor.pending():
            results.extend(executor.wait())
        wall = time.perf_counter() - start
    finally:
        executor.close()
    errors = [r.error for _, r in results if r.error]
    if errors:
        raise RuntimeError(f"a benchmark trial failed: {errors[0]}")
    outcomes = [r.outcome for _, r in results]
    by_index = {key: o for (key, _), o in zip(results, outcomes, strict=True)}
    return {
        "workers": workers,
        "trials": len(xs),
        "wall_s": wall,
        "trials_per_s": len(xs) / wall,
        "sim_s": sum(o["time_s"] for o in outcomes),
        "cpu_s_per_trial": sum(o["worker_cpu_s"] for o in outcomes) / len(outcomes),
        "cpu_s": [by_index[i]["worker_cpu_s"] for i in range(len(xs))],  # in submission order
        "peak_rss_mb": max(o["worker_maxrss_kb"] for o in outcomes) / 1024.0,
        "fitness": sorted((i, o["fitness"]) for (i, _), o in zip(results, outcomes, strict=True)),
    }


def parallel(
    n_trials: int, max_workers: int, repeats: int = 1, *, d_exp_m: float | None = None
) -> dict[str, Any]:
    """Trials per second for 1..max_workers workers on the same batch; the efficiency.

    ``parallel_efficiency`` is that of as many workers as cores (or ``max_workers``
    if fewer); more workers than cores show what oversubscription costs.

    The batch is the same for every worker count (same vectors, same seeds), so
    the results must agree; the trials per second are the best of ``repeats``.
    """
    objective, xs = episode_like_batch(n_trials, d_exp_m=d_exp_m)
    rows: dict[int, dict[str, Any]] = {}
    for _ in range(repeats):
        for workers in range(1, max_workers + 1):
            row = run_batch(objective, xs, workers)
            if workers in rows:
                if row["fitness"] != rows[workers]["fitness"]:
                    raise RuntimeError("the same batch gave different results")
                if row["trials_per_s"] <= rows[workers]["trials_per_s"]:
                    row = rows[workers] | {
                        "peak_rss_mb": max(row["peak_rss_mb"], rows[workers]["peak_rss_mb"])
                    }
            rows[workers] = row
    fitness = {w: r.pop("fitness") for w, r in rows.items()}
    # what the batch's trial lengths allow: the one-worker CPU times dealt out in
    # order to whichever worker is free (as the executor does), on ideal cores
    durations = rows[1]["cpu_s"]
    for row in rows.values():
        del row["cpu_s"]
    if len({tuple(f) for f in fitness.values()}) != 1:
        raise RuntimeError("different worker counts gave different results")
    cores = min(max_workers, os.cpu_count() or 1)
    one = rows[1]["trials_per_s"]
    one_cpu = rows[1]["cpu_s_per_trial"]
    for workers, row in rows.items():
        row["efficiency"] = round(row["trials_per_s"] / one / workers, 3)
        # what W processes side by side cost each other (caches, memory bandwidth),
        # whatever else holds the cores: the efficiency of a quiet machine, at best
        row["cpu_efficiency"] = round(one_cpu / row["cpu_s_per_trial"], 3)
        row["schedule_bound_efficiency"] = round(
            sum(durations) / (workers * makespan(durations, [len(durations)], workers)), 3
        )
        row["cpu_s_per_trial"] = round(row["cpu_s_per_trial"], 3)
        row["wall_s"] = round(row["wall_s"], 2)
        row["trials_per_s"] = round(row["trials_per_s"], 3)
        row["sim_s"] = round(row["sim_s"], 1)
        row["peak_rss_mb"] = round(row["peak_rss_mb"], 1)
    return {
        "trials": n_trials,
        "by_workers": [rows[w] for w in sorted(rows)],
        "parallel_efficiency": rows[cores]["efficiency"],
        "parallel_efficiency_workers": cores,
        "cpu_efficiency": rows[cores]["cpu_efficiency"],
        "schedule_bound_efficiency": rows[cores]["schedule_bound_efficiency"],
        "peak_rss_mb": max(r["peak_rss_mb"] for r in rows.values()),
    }


def _standing_rate(args: tuple[Any, float]) -> float:
    """In a worker: wait for the others, then ``mj_step`` the standing robot (steps per wall s)."""
    from gaitopt.bench.throughput import physics_steps_per_s

    barrier, sim_seconds = args
    physics_steps_per_s(0.5)  # compile the model and warm up before the start
    barrier.wait()
    start = time.perf_counter()
    physics_steps_per_s(sim_seconds)
    return sim_seconds / (time.perf_counter() - start)


def machine_ceiling(
    max_workers: int, sim_seconds: float = 20.0, repeats: int = 1
) -> dict[str, Any]:
    """What W processes running nothing but MuJoCo get from this machine, W = 1..max_workers.

    Each process steps the standing robot for ``sim_seconds`` (no gaitopt code, no
    communication: they share nothing but the machine), all starting together; the
    efficiency is the mean per-process rate with W processes over the rate of one.
    It is the ceiling of any parallel efficiency measured here: where it is below 1,
    the cores slow each other down (shared caches, memory bandwidth, or a virtual
    machine's cores sharing physical ones), whatever the code does. Best of
    ``repeats``.
    """
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    rates: dict[int, float] = {}
    for _ in range(repeats):
        for workers in range(1, max_workers + 1):
            with ctx.Manager() as manager:
                barrier = manager.Barrier(workers)
                with ctx.Pool(workers) as pool:
                    per_process = pool.map(_standing_rate, [(barrier, sim_seconds)] * workers)
            rates[workers] = max(rates.get(workers, 0.0), float(np.mean(per_process)))
    one = rates[1]
    return {
        "sim_seconds": sim_seconds,
        "by_workers": [
            {"workers": w, "sim_s_per_wall_s": round(r, 1), "efficiency": round(r / one, 3)}
            for w, r in sorted(rates.items())
        ],
    }
