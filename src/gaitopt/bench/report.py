"""``gaitopt bench``: every measurement, as text or JSON."""

from __future__ import annotations

import json
import os
import resource
import sys
from collections.abc import Callable, Sequence
from typing import Any

from gaitopt.bench.episode import EPISODE_TRIALS, d_exp_growth, episode_wall_s
from gaitopt.bench.parallel import machine_ceiling, parallel
from gaitopt.bench.throughput import throughput
from gaitopt.sim.trial import shared_robot


def run_all(
    *,
    sim_seconds: float = 10.0,
    repeats: int = 3,
    parallel_trials: int = 16,
    workers: int | None = None,
    episode_trials: int | None = EPISODE_TRIALS,
    distances_m: Sequence[float] = (1.0, 2.0, 4.5),
    parallel_d_exp_m: float | None = None,
    max_parallel: int | None = None,
    episode_serial: bool = False,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Every figure of ``gaitopt bench``; ``episode_trials=None`` skips the episode."""
    import mujoco

    say = progress or (lambda _msg: None)
    workers = workers or os.cpu_count() or 1
    result: dict[str, Any] = {
        "machine": {
            "cpus": os.cpu_count(),
            "load_average_start": [round(x, 2) for x in os.getloadavg()],
            "python": sys.version.split()[0],
            "mujoco": mujoco.__version__,
            "timestep_s": shared_robot().model.opt.timestep,
        }
    }
    say("throughput (physics, trial, replay)")
    result.update(throughput(sim_seconds, repeats))
    sweep = max_parallel or workers
    say(f"parallel: {parallel_trials} trials on 1..{sweep} workers")
    par = parallel(parallel_trials, sweep, repeats, d_exp_m=parallel_d_exp_m)
    result["parallel_efficiency"] = par["parallel_efficiency"]
    result["cpu_efficiency"] = par["cpu_efficiency"]
    result["peak_rss_mb"] = par["peak_rss_mb"]
    result["parallel"] = par
    say(f"machine ceiling: MuJoCo alone in 1..{sweep} processes")
    ceiling = machine_ceiling(sweep, sim_seconds=2 * sim_seconds, repeats=repeats)
    result["machine_parallel_efficiency"] = next(
        r["efficiency"]
        for r in ceiling["by_workers"]
        if r["workers"] == par["parallel_efficiency_workers"]
    )
    result["machine_ceiling"] = ceiling
    say(f"cost growth against d_exp {list(distances_m)}")
    result["d_exp_growth"] = d_exp_growth(distances_m)
    if episode_trials is not None:
        say(f"episode: pgrl2 on P1, {episode_trials} trials, {workers} workers")
        episode = episode_wall_s(episode_trials, workers)
        result["episode_wall_s"] = episode["wall_s"]
        result["episode"] = episode
        if episode_serial and workers > 1:
            say(f"episode again on 1 worker, {episode_trials} trials")
            serial = episode_wall_s(episode_trials, 1)
            result["episode_serial"] = serial
            # same trials (same seeds, same optimiser), so wall times compare directly
            result["episode_parallel_efficiency"] = round(
                serial["wall_s"] / episode["wall_s"] / min(workers, os.cpu_count() or 1), 3
            )
    result["machine"]["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    result["driver_peak_rss_mb"] = round(
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1
    )
    return result


SUMMARY_KEYS = (
    "timestep_s",
    "trial_cpu_s_per_sim_s",
    "default_trial_cpu_s",
    "physics_steps_per_s",
    "trial_steps_per_s",
    "ratio",
    "replay_steps_per_s",
    "replay_ratio",
    "parallel_efficiency",
    "machine_parallel_efficiency",
    "cpu_efficiency",
    "peak_rss_mb",
    "episode_wall_s",
    "episode_parallel_efficiency",
)


REPLAY_RATIO_TARGET = 0.9
"""The trial loop's target: a trial runs at >= 0.9 of MuJoCo replaying its motion."""


def format_result(result: dict[str, Any]) -> str:
    """The headline figures, then the tables, as plain text."""
    lines = [f"{k:28s} {result[k]}" for k in SUMMARY_KEYS if k in result]
    if result.get("replay_ratio") is not None:
        met = "met" if result["replay_ratio"] >= REPLAY_RATIO_TARGET else "NOT met"
        lines.append(
            f"the trial loop: trial / replay {result['replay_ratio']} against the target "
            f"{REPLAY_RATIO_TARGET} ({met})"
        )
    m = result["machine"]
    lines.append(
        f"machine: {m['cpus']} cpus, load average {m['load_average_start']} -> "
        f"{m.get('load_average_end')}, mujoco {m['mujoco']}, python {m['python']}"
    )
    lines.append("parallel trials (same batch, same seeds):")
    for row in result["parallel"]["by_workers"]:
        lines.append(
            f"  {row['workers']} workers: {row['trials_per_s']:.3f} trials/s, "
            f"efficiency {row['efficiency']:.3f}, CPU s/trial {row['cpu_s_per_trial']:.3f} "
            f"(cpu efficiency {row['cpu_efficiency']:.3f}), peak RSS {row['peak_rss_mb']:.0f} MB, "
            f"the batch's trial lengths allow {row['schedule_bound_efficiency']:.3f}"
        )
    lines.append("MuJoCo alone in W processes at once (the machine's ceiling):")
    for row in result["machine_ceiling"]["by_workers"]:
        lines.append(
            f"  {row['workers']} processes: {row['sim_s_per_wall_s']} simulated s per wall s "
            f"each, efficiency {row['efficiency']:.3f}"
        )
    lines.append("trial time against d_exp (default gait):")
    for row in result["d_exp_growth"]["trials"]:
        lines.append(
            f"  d_exp {row['d_exp_m']:4.1f} m seed {row['seed']}: {row['reason']:8s} "
            f"{row['sim_s']:6.1f} s simulated in {row['cpu_s']:6.2f} s CPU "
            f"({row['wall_s']:.2f} s wall)"
        )
    fit = result["d_exp_growth"]["fit"]
    if fit:
        lines.append(f"  cpu_s = {fit['cpu_s_at_0_m']} + {fit['cpu_s_per_m']} * d_exp_m")
    if "episode" in result:
        e = result["episode"]
        lines.append(
            f"episode: {e['trials']} trials on {e['workers']} workers in {e['wall_s']} s "
            f"({e['per_trial_s']} s/trial; 1000 trials ~ {e['extrapolated_1000_trials_s']} s)"
        )
    if "episode" in result:
        bound = result["episode"]["schedule_bound_efficiency"]
        lines.append(
            "episode's batches allow at most this efficiency: "
            + ", ".join(f"{w} workers {v}" for w, v in bound.items())
        )
    if "episode_serial" in result:
        e = result["episode_serial"]
        lines.append(f"episode on 1 worker: {e['wall_s']} s")
    return "\n".join(lines)


QUICK = {
    "sim_seconds": 2.0,
    "repeats": 1,
    "parallel_trials": 2,
    "episode_trials": 4,
    "distances_m": (0.3, 0.6),
    "parallel_d_exp_m": 0.5,
}
"""``gaitopt bench --quick``: every code path on tiny sizes (a smoke test, not figures)."""


def main_args(args: Any) -> int:
    """``gaitopt bench``: run everything, print text or JSON."""
    sizes: dict[str, Any] = {
        "sim_seconds": args.sim_seconds,
        "repeats": args.repeats,
        "parallel_trials": args.parallel_trials,
        "episode_trials": args.episode_trials,
    }
    if args.quick:
        sizes = dict(QUICK)
        if args.episode_trials != EPISODE_TRIALS:
            sizes["episode_trials"] = args.episode_trials
    if sizes["episode_trials"] == 0:
        sizes["episode_trials"] = None
    result = run_all(
        **sizes,
        workers=args.workers,
        max_parallel=args.max_parallel,
        episode_serial=args.episode_serial,
        progress=None if args.json else lambda msg: print(f"bench: {msg}", file=sys.stderr),
    )
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(format_result(result))
    return 0
