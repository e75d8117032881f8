"""Which physics timestep keeps the fitness landscape: candidates against the 2.008 ms model.

    python bench/timestep_fidelity.py [--workers 2] [--out docs/data/timestep_fidelity.json]
        [--part landscape ablation cost] [--candidates 4 3 2] [--reference 6]

The control tick stays 1/83 s; a candidate takes fewer physics steps per tick
(``TrialDefinition.physics_steps_per_tick``: 4 = 3.012 ms, 3 = 4.016 ms, 2 = 6.024 ms)
against the reference's 6 (2.008 ms, the model before the 3.012 ms one). Measured:

- ``landscape``: 200 gaits of P1 of three kinds (80 uniform in the box, 80 near the
  hand-tuned gait with 3 % of each range as standard deviation, 40 best trials of
  two short searches on the reference model: PGRL 2 and PSO 1, 150 trials each).
  Each gait runs once per candidate at the gait's seed, and twice on the reference:
  at that seed and at another (the trial's own noise floor). For each candidate:
  Pearson and Spearman correlation with the reference at the same seed, mean
  absolute difference, falls, time-outs, ``unstable`` counts, exact McNemar tests of
  the paired falls and time-outs, and the verdict of
  :func:`gaitopt.bench.fidelity.is_faithful`.
- ``means``: the gaits found by search again, each at 5 seeds per model, so that the
  gait's own effect shows through the noise: the mean over seeds A under the
  candidate against the reference's mean over other seeds B, next to the
  reference's own mean over seeds A against it (both predict an independent
  measurement of the reference's landscape; a faithful candidate predicts it as
  well as the reference itself does). Needs ``landscape`` first (its gaits).
- ``ablation``: the 50-seed feedback ablation (``gaitopt ablation --seeds 50``) at
  each model.
- ``cost``: in this one process, models interleaved, best of ``--repeats``: CPU
  seconds of a default 4.5 m trial (seed 0) and of a batch of 20 random P1 gaits.

It prints markdown tables and writes every trial to ``--out`` (JSON).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt import params as gait_params
from gaitopt import physics
from gaitopt.bench import fidelity
from gaitopt.optim import base, registry
from gaitopt.robots import jupp
from gaitopt.sim.ablation import run_ablation
from gaitopt.sim.disturbances import World
from gaitopt.sim.trial import TrialDefinition, run_trial

ALT_SEED_OFFSET = 1_000_003
"""The reference's second trial of a gait runs at its seed plus this."""

GAIT_SEED = 2026
SEARCH_TRIALS = 150
SEARCH_KEEP = 20


NO_TILT = dataclasses.replace(World(), floor_tilt_max_rad=0.0)
"""Every disturbance but the floor tilt, which the 6-step reference model cannot have.

The 6-step model is kept as runs made before the 3.012 ms model stored it, whose floor tilt MuJoCo
ignored (``gaitopt.sim.disturbances.apply_to_model``); so every model is compared
without it. The tilt's draw still consumes the generator, so the other disturbances
of a seed are the same as with it (and as when this comparison was first run, before
the tilt acted).
"""


def settings(steps: int) -> TrialDefinition:
    """The trial settings of a model in this comparison: ``steps`` per tick, no tilt."""
    return TrialDefinition(physics_steps_per_tick=steps, world=NO_TILT)


def trial(job: tuple[list[float], int, int]) -> dict[str, Any]:
    """One trial of a P1 gait (unit vector) at ``steps`` physics steps per tick."""
    x, steps, seed = job
    gait = gait_params.P1.to_physical(np.asarray(x), gait_params.DEFAULTS)
    start = time.process_time()
    outcome = run_trial(gait, settings(steps), seed)
    return {
        "fitness": outcome.fitness,
        "reason": outcome.reason,
        "time_s": outcome.time_s,
        "cpu_s": time.process_time() - start,
    }


@dataclasses.dataclass(frozen=True)
class P1Fitness:
    """``objective(x, rng)`` for ``gaitopt.optim.base.run``: P1 on a given model."""

    steps: int

    def __call__(self, x: np.ndarray, rng: np.random.Generator) -> float:
        seed = int(rng.integers(2**31))
        return trial((list(x), self.steps, seed))["fitness"]


def found_gaits(reference: int, pool: ProcessPoolExecutor) -> list[list[float]]:
    """The best trials of two short searches on the reference model (PGRL 2, PSO 1)."""
    x0 = np.clip(gait_params.P1.to_unit(gait_params.DEFAULTS), 0.0, 1.0)
    gaits: list[list[float]] = []
    for method, preset, seed in (("pgrl", "pgrl2", 11), ("pso", "pso1", 12)):
        opt = registry.create(
            method,
            n_dims=gait_params.P1.n_dims,
            budget=SEARCH_TRIALS,
            seed=seed,
            x0=x0,
            preset=preset,
        )
        result = base.run(opt, P1Fitness(reference), SEARCH_TRIALS, executor=pool, noise_seed=seed)
        seen: set[tuple[float, ...]] = set()
        for t in sorted(result.trials, key=lambda t: -t.value):
            key = tuple(np.round(t.x, 12))
            if key not in seen:
                seen.add(key)
                gaits.append([float(v) for v in t.x])
            if len(seen) == SEARCH_KEEP:
                break
    return gaits


def gait_sample(reference: int, pool: ProcessPoolExecutor) -> dict[str, list[list[float]]]:
    rng = np.random.default_rng(GAIT_SEED)
    n = gait_params.P1.n_dims
    x0 = np.clip(gait_params.P1.to_unit(gait_params.DEFAULTS), 0.0, 1.0)
    uniform = rng.uniform(0.0, 1.0, (80, n))
    near = np.clip(x0 + rng.normal(0.0, 0.03, (80, n)), 0.0, 1.0)
    return {
        "uniform": uniform.tolist(),
        "near hand-tuned": near.tolist(),
        "found by search": found_gaits(reference, pool),
    }


def landscape(reference: int, candidates: list[int], pool: ProcessPoolExecutor) -> dict[str, Any]:
    kinds = gait_sample(reference, pool)
    gaits = [(kind, x) for kind, xs in kinds.items() for x in xs]
    seeds = [10_000 + i for i in range(len(gaits))]
    models = [("reference", reference, 0), ("reference, other seed", reference, ALT_SEED_OFFSET)]
    models += [(f"{c} steps", c, 0) for c in candidates]
    jobs = [
        (x, steps, seed + off)
        for _, steps, off in models
        for (_, x), seed in zip(gaits, seeds, strict=True)
    ]
    results = list(pool.map(trial, jobs, chunksize=4))
    n = len(gaits)
    by_model = {name: results[i * n : (i + 1) * n] for i, (name, _, _) in enumerate(models)}
    return {
        "kinds": [kind for kind, _ in gaits],
        "gaits": [x for _, x in gaits],
        "seeds": seeds,
        "models": {name: steps for name, steps, _ in models},
        "trials": by_model,
    }


def agreements(data: dict[str, Any]) -> dict[str, dict[str, fidelity.Agreement]]:
    """Per model (and the noise floor), per gait kind and overall."""
    kinds = np.asarray(data["kinds"])
    ref = data["trials"]["reference"]
    out: dict[str, dict[str, fidelity.Agreement]] = {}
    for name, trials in data["trials"].items():
        if name == "reference":
            continue
        rows: dict[str, fidelity.Agreement] = {}
        for kind in ["all", *dict.fromkeys(data["kinds"])]:
            idx = np.arange(len(kinds)) if kind == "all" else np.flatnonzero(kinds == kind)
            rows[kind] = fidelity.agreement(
                [ref[i]["fitness"] for i in idx],
                [trials[i]["fitness"] for i in idx],
                [ref[i]["reason"] for i in idx],
                [trials[i]["reason"] for i in idx],
            )
        out[name] = rows
    return out


def landscape_table(data: dict[str, Any]) -> str:
    table = agreements(data)
    floor = table["reference, other seed"]
    lines = [
        "| model against 2.008 ms, same seed | gaits | Pearson | Spearman | mean abs diff "
        "| falls (ref / model, McNemar p) | time-outs (ref / model, p) | unstable | faithful |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, rows in table.items():
        steps = data["models"][name]
        label = (
            "2.008 ms, another seed (noise floor)"
            if name == "reference, other seed"
            else f"{1000 * jupp.physics_timestep_s(steps):.3f} ms ({steps} steps)"
        )
        for kind, a in rows.items():
            faithful = (
                ""
                if name == "reference, other seed"
                else ("yes" if fidelity.is_faithful(a, floor[kind]) else "no")
            )
            lines.append(
                f"| {label} | {kind} ({a.n}) | {a.pearson:.3f} | {a.spearman:.3f} "
                f"| {a.mean_abs_diff:.3f} | {a.falls_a} / {a.falls_b}, {a.falls_p:.2f} "
                f"| {a.timeouts_a} / {a.timeouts_b}, {a.timeouts_p:.2f} "
                f"| {a.unstable_a} / {a.unstable_b} | {faithful} |"
            )
    cpu = {
        name: float(np.median([t["cpu_s"] for t in trials]))
        for name, trials in data["trials"].items()
    }
    lines.append("")
    lines.append(
        "Median CPU s per trial of these gaits (worker processes, not interleaved): "
        + ", ".join(f"{k}: {v:.3f}" for k, v in cpu.items())
    )
    return "\n".join(lines)


MEAN_SEEDS = 5


def means(
    reference: int, candidates: list[int], landscape_data: dict[str, Any], pool: ProcessPoolExecutor
) -> dict[str, Any]:
    """Per found gait, the mean fitness over ``MEAN_SEEDS`` seeds of each model."""
    found = [
        x
        for x, kind in zip(landscape_data["gaits"], landscape_data["kinds"], strict=True)
        if kind == "found by search"
    ]
    seeds_a = [[20_000 + 100 * i + k for k in range(MEAN_SEEDS)] for i in range(len(found))]
    seeds_b = [[s + ALT_SEED_OFFSET for s in row] for row in seeds_a]
    models = [
        ("reference, seeds A", reference, seeds_a),
        ("reference, seeds B", reference, seeds_b),
    ]
    models += [(f"{c} steps, seeds A", c, seeds_a) for c in candidates]
    out: dict[str, Any] = {"gaits": found, "models": {}}
    for name, steps, seeds in models:
        jobs = [(x, steps, seed) for x, row in zip(found, seeds, strict=True) for seed in row]
        results = list(pool.map(trial, jobs, chunksize=2))
        fitness = np.array([r["fitness"] for r in results]).reshape(len(found), MEAN_SEEDS)
        out["models"][name] = {"steps": steps, "mean_fitness": fitness.mean(axis=1).tolist()}
    return out


def means_table(data: dict[str, Any], resamples: int = 4000) -> str:
    """Correlations with the reference's mean over seeds B, and for each candidate a
    bootstrap 95 % interval (gaits resampled, fixed generator) of its Pearson minus the
    reference's own."""
    target = np.asarray(data["models"]["reference, seeds B"]["mean_fitness"])
    own = np.asarray(data["models"]["reference, seeds A"]["mean_fitness"])
    rng = np.random.default_rng(GAIT_SEED + 2)
    picks = rng.integers(0, len(target), (resamples, len(target)))
    lines = [
        f"| mean of {MEAN_SEEDS} seeds A, found gaits | against the 2.008 ms model's mean of "
        f"{MEAN_SEEDS} other seeds B: Pearson | Spearman | mean fitness "
        "| Pearson minus the reference's own, 95 % bootstrap interval |",
        "|---|---|---|---|---|",
    ]
    for name, row in data["models"].items():
        if name == "reference, seeds B":
            continue
        m = np.asarray(row["mean_fitness"])
        label = f"{1000 * jupp.physics_timestep_s(row['steps']):.3f} ms"
        interval = ""
        if name.startswith("reference"):
            label += " (the reference itself)"
        else:
            diffs = [
                fidelity.pearson(m[i], target[i]) - fidelity.pearson(own[i], target[i])
                for i in picks
            ]
            low, high = np.percentile(diffs, [2.5, 97.5])
            interval = f"{low:+.2f} to {high:+.2f}"
        lines.append(
            f"| {label} | {fidelity.pearson(m, target):.3f} | {fidelity.spearman(m, target):.3f} "
            f"| {float(np.mean(m)):.3f} | {interval} |"
        )
    return "\n".join(lines)


def ablation(reference: int, candidates: list[int], pool: ProcessPoolExecutor) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for steps in [reference, *candidates]:
        summaries, _ = run_ablation(
            gait_params.DEFAULTS,
            range(50),
            settings=settings(steps),
            executor=pool,
        )
        out[str(steps)] = [dataclasses.asdict(s) for s in summaries]
    return out


def ablation_table(data: dict[str, Any]) -> str:
    lines = [
        "| model | variant | falls / 50 | time-outs | mean fitness | median speed (m/s) |",
        "|---|---|---|---|---|---|",
    ]
    for steps, summaries in data.items():
        label = f"{1000 * jupp.physics_timestep_s(int(steps)):.3f} ms"
        for s in summaries:
            lines.append(
                f"| {label} | {s['name']} | {s['falls']} | {s['timeouts']} "
                f"| {s['mean_fitness']:.3f} | {s['median_speed_mps']:.3f} |"
            )
    return "\n".join(lines)


def cost(reference: int, candidates: list[int], repeats: int) -> dict[str, Any]:
    """CPU seconds, this process, models interleaved, best of ``repeats``."""
    rng = np.random.default_rng(GAIT_SEED + 1)
    batch = rng.uniform(0.0, 1.0, (20, gait_params.P1.n_dims)).tolist()
    x0 = np.clip(gait_params.P1.to_unit(gait_params.DEFAULTS), 0.0, 1.0).tolist()
    models = [reference, *candidates]
    trial((x0, reference, 0))  # compile the model outside the timing
    best = {m: {"default_trial_cpu_s": np.inf, "random_batch_cpu_s": np.inf} for m in models}
    for _ in range(repeats):
        for steps in models:
            one = trial((x0, steps, 0))
            best[steps]["default_trial_cpu_s"] = min(
                best[steps]["default_trial_cpu_s"], one["cpu_s"]
            )
            best[steps]["default_trial_sim_s"] = one["time_s"]
            start = time.process_time()
            for i, x in enumerate(batch):
                trial((x, steps, 500 + i))
            spent = time.process_time() - start
            best[steps]["random_batch_cpu_s"] = min(best[steps]["random_batch_cpu_s"], spent)
    ref = best[reference]
    for steps in models:
        b = best[steps]
        b["default_trial_ratio"] = b["default_trial_cpu_s"] / ref["default_trial_cpu_s"]
        b["random_batch_ratio"] = b["random_batch_cpu_s"] / ref["random_batch_cpu_s"]
    return {str(k): v for k, v in best.items()}


def cost_table(data: dict[str, Any]) -> str:
    lines = [
        "| model | default 4.5 m trial (CPU s) | of 2.008 ms "
        "| 20 random gaits (CPU s) | of 2.008 ms |",
        "|---|---|---|---|---|",
    ]
    for steps, b in data.items():
        label = f"{1000 * jupp.physics_timestep_s(int(steps)):.3f} ms ({steps} steps)"
        lines.append(
            f"| {label} | {b['default_trial_cpu_s']:.3f} | {b['default_trial_ratio']:.3f} "
            f"| {b['random_batch_cpu_s']:.2f} | {b['random_batch_ratio']:.3f} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--reference", type=int, default=physics.LEGACY_PHYSICS_STEPS_PER_TICK)
    parser.add_argument("--candidates", type=int, nargs="+", default=[4, 3, 2])
    parser.add_argument(
        "--part",
        nargs="+",
        choices=("landscape", "means", "ablation", "cost"),
        default=["landscape", "ablation", "cost"],
    )
    parser.add_argument("--out", type=Path, default=Path("docs/data/timestep_fidelity.json"))
    parser.add_argument(
        "--print-only", action="store_true", help="print the tables of --out, run nothing"
    )
    args = parser.parse_args()
    if args.print_only:
        args.part = []
    result: dict[str, Any] = json.loads(args.out.read_text()) if args.out.exists() else {}
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        if "landscape" in args.part:
            result["landscape"] = landscape(args.reference, args.candidates, pool)
        if "means" in args.part:
            result["means"] = means(args.reference, args.candidates, result["landscape"], pool)
        if "ablation" in args.part:
            result["ablation"] = ablation(args.reference, args.candidates, pool)
    if "cost" in args.part:
        result["cost"] = cost(args.reference, args.candidates, args.repeats)
    if args.part:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=1) + "\n")
    if "landscape" in result:
        print(landscape_table(result["landscape"]), end="\n\n")
    if "means" in result:
        print(means_table(result["means"]), end="\n\n")
    if "ablation" in result:
        print(ablation_table(result["ablation"]), end="\n\n")
    if "cost" in result:
        print(cost_table(result["cost"]))


if __name__ == "__main__":
    main()
