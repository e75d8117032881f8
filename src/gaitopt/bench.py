"""What a simulated trial costs: the measurements behind ``gaitopt bench`` and ``--dry-run``.

Every rate is the best of a few repeats (the least disturbed by other load), and
every comparison is measured in the same run, interleaved, on the same model:

- ``physics_steps_per_s``: ``mj_step`` on the standing robot with constant targets;
- ``trial_steps_per_s``: physics steps per second inside ``run_trial`` (gait engine,
  feedback, noise, pushes, bookkeeping), and ``ratio`` = trial / physics;
- ``replay_steps_per_s``: ``mj_step`` alone replaying the trial's own controls and
  pushes tick by tick (the same walking physics, bit for bit, with no Python in the
  loop), and ``replay_ratio`` = trial / replay;
- ``parallel_efficiency``: trials per second of an episode-like batch with W worker
  processes / (trials per second with one) / W, and the same for 1..W workers;
- ``peak_rss_mb``: the largest peak resident memory of a worker process;
- ``episode_wall_s``: ``gaitopt optimize --config pgrl2`` (PGRL 2 on P1) end to end,
  storage included, with ``--episode-trials`` trials (1000 is the paper's episode);
- cost growth: trial wall time against ``d_exp``.

``estimate_plans`` is ``gaitopt experiment --dry-run``'s estimate: calibration
trials of each configuration's start gait, in this process, nothing stored.
"""

from __future__ import annotations

import dataclasses
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt.sim.trial import TrialSettings, run_trial, shared_robot

EPISODE_TRIALS = 1000
"""The paper's budget of one episode."""

cpu_clock = time.process_time
"""The clock of the in-process rates: this process's CPU time, not wall time.

On a loaded machine wall time also counts the time other processes held the core;
CPU time does not (caches and memory bandwidth are still shared). Parallel and
episode figures are wall times: there, waiting is part of the cost.
"""


def _best(repeats: int, measure: Callable[[], float]) -> float:
    return max(measure() for _ in range(repeats))


def physics_steps_per_s(sim_seconds: float) -> float:
    """``mj_step`` on the standing robot, targets held constant (no Python in the loop)."""
    import mujoco

    from gaitopt.gait.engine import EngineConstants, GaitEngine, Sensors
    from gaitopt.params import DEFAULTS
    from gaitopt.sim import jupp

    robot = shared_robot()
    standing = GaitEngine(DEFAULTS, EngineConstants()).tick(Sensors(), 0.0)
    robot.reset(standing)
    m, d = robot.model, robot.data
    n_ticks = int(sim_seconds / robot.control_dt_s)
    start = cpu_clock()
    for _ in range(n_ticks):
        mujoco.mj_step(m, d, nstep=jupp.PHYSICS_SUBSTEPS)
    return n_ticks * jupp.PHYSICS_SUBSTEPS / (cpu_clock() - start)


def _long_trial(sim_seconds: float) -> TrialSettings:
    # a far away goal: the trial runs for exactly sim_seconds unless the robot falls
    return TrialSettings(d_exp_m=1000.0, time_limit_s=sim_seconds)


def trial_steps_per_s(sim_seconds: float, seed: int = 0) -> tuple[float, str]:
    """Physics steps per wall-clock second inside one ``run_trial`` of the default gait."""
    from gaitopt.params import DEFAULTS

    robot = shared_robot()
    start = cpu_clock()
    outcome = run_trial(DEFAULTS, _long_trial(sim_seconds), seed)
    wall = cpu_clock() - start
    return outcome.time_s / robot.model.opt.timestep / wall, outcome.reason


def record_trial(settings: TrialSettings, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """Run one trial of the default gait, recording (ctrl, trunk push) before each tick."""
    from gaitopt.params import DEFAULTS

    robot = shared_robot()
    xfrc = robot.data.xfrc_applied[robot.torso_id]
    records: list[tuple[np.ndarray, np.ndarray]] = []
    original = robot.step

    def recording_step(targets: Any) -> None:
        records.append((np.array(targets, dtype=float), xfrc.copy()))
        original(targets)

    robot.step = recording_step  # type: ignore[method-assign]
    try:
        run_trial(DEFAULTS, settings, seed)
    finally:
        del robot.step
    return records


def replay(
    records: Sequence[tuple[np.ndarray, np.ndarray]], settings: TrialSettings, seed: int = 0
) -> tuple[float, np.ndarray]:
    """``mj_step`` alone through recorded ticks: (wall time, final qpos).

    Starts as the trial did (same disturbed model, same standing pose), so it is
    the same physics bit for bit, without the gait in the loop.
    """
    import mujoco

    from gaitopt.gait.engine import FeedbackSwitches, GaitEngine, Sensors
    from gaitopt.params import DEFAULTS
    from gaitopt.sim import disturbances, jupp

    robot = shared_robot()
    xfrc = robot.data.xfrc_applied[robot.torso_id]
    draw = disturbances.sample(
        settings.disturbances, robot.model.nu, settings.time_limit_s, np.random.default_rng(seed)
    )
    engine = GaitEngine(
        DEFAULTS,
        constants=settings.engine,
        feedback=FeedbackSwitches(settings.gyro_feedback, settings.phase_reset),
    )
    disturbances.apply_to_model(robot, draw)
    try:
        robot.reset(engine.tick(Sensors(), 0.0))
        m, d = robot.model, robot.data
        start = cpu_clock()
        for ctrl, push in records:
            d.ctrl[:] = ctrl
            xfrc[:] = push
            mujoco.mj_step(m, d, nstep=jupp.PHYSICS_SUBSTEPS)
        wall = cpu_clock() - start
        qpos = d.qpos.copy()
    finally:
        robot.data.xfrc_applied[:] = 0.0
        disturbances.reset_model(robot)
    return wall, qpos


def replay_wall_s(settings: TrialSettings, seed: int = 0) -> float:
    """Wall time of ``mj_step`` alone replaying the default gait's trial (see :func:`replay`)."""
    return replay(record_trial(settings, seed), settings, seed)[0]


def throughput(sim_seconds: float = 10.0, repeats: int = 3) -> dict[str, Any]:
    """Physics, trial and replay rates, interleaved, best of ``repeats``."""
    robot = shared_robot()  # compile once, outside the timing
    dt = robot.model.opt.timestep
    raw = trial = replay = 0.0
    reason = ""
    settings = _long_trial(sim_seconds)
    for _ in range(repeats):
        raw = max(raw, physics_steps_per_s(sim_seconds))
        rate, reason = trial_steps_per_s(sim_seconds)
        trial = max(trial, rate)
        steps = round(sim_seconds / dt) if reason == "timeout" else None
        wall = replay_wall_s(settings)
        if steps is not None:
            replay = max(replay, steps / wall)
    return {
        "physics_steps_per_s": round(raw),
        "trial_steps_per_s": round(trial),
        "ratio": round(trial / raw, 3),
        "replay_steps_per_s": round(replay) if replay else None,
        "replay_ratio": round(trial / replay, 3) if replay else None,
        "physics_realtime_factor": round(raw * dt, 1),
        "trial_realtime_factor": round(trial * dt, 1),
        "trial_end": reason,
    }


# --- parallel trials ------------------------------------------------------------------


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
    return {
        "workers": workers,
        "trials": len(xs),
        "wall_s": wall,
        "trials_per_s": len(xs) / wall,
        "sim_s": sum(o["time_s"] for o in outcomes),
        "cpu_s_per_trial": sum(o["worker_cpu_s"] for o in outcomes) / len(outcomes),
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
        "peak_rss_mb": max(r["peak_rss_mb"] for r in rows.values()),
    }


# --- cost growth and the whole episode ------------------------------------------------


def d_exp_growth(distances_m: Sequence[float], seeds: Sequence[int] = (0, 1)) -> dict[str, Any]:
    """CPU, wall and simulated time of the default gait's trials against ``d_exp``.

    Also a least-squares line ``cpu_s = a + b * d_exp_m`` over the trials that
    reached d_exp, for predicting other distances.
    """
    from gaitopt.params import DEFAULTS

    shared_robot()
    rows = []
    for d in distances_m:
        settings = TrialSettings(d_exp_m=d, time_limit_s=max(60.0, 30.0 * d))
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
    from gaitopt.experiments.store import open_store

    [reference] = cfg.resolve("pgrl2").configurations
    config = reference.with_overrides(budget_trials=n_trials, episodes=1)
    with open_store(db, create=False) as store:
        records = store.search_trials(run, 0)
    ordered = [records[i] for i in sorted(records)]
    durations = [r.duration_s for r in ordered]
    batches = episode_batches(config, [float(r.outcome["fitness"]) for r in ordered])
    total = sum(durations)
    return {w: round(total / (w * makespan(durations, batches, w)), 3) for w in workers}


# --- the dry run's estimate -----------------------------------------------------------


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


# --- everything -----------------------------------------------------------------------


def run_all(
    *,
    sim_seconds: float = 10.0,
    repeats: int = 3,
    parallel_trials: int = 8,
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
    par = parallel(parallel_trials, sweep, d_exp_m=parallel_d_exp_m)
    result["parallel_efficiency"] = par["parallel_efficiency"]
    result["cpu_efficiency"] = par["cpu_efficiency"]
    result["peak_rss_mb"] = par["peak_rss_mb"]
    result["parallel"] = par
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
    "physics_steps_per_s",
    "trial_steps_per_s",
    "ratio",
    "replay_steps_per_s",
    "replay_ratio",
    "parallel_efficiency",
    "cpu_efficiency",
    "peak_rss_mb",
    "episode_wall_s",
    "episode_parallel_efficiency",
)


def format_result(result: dict[str, Any]) -> str:
    """The headline figures, then the tables, as plain text."""
    lines = [f"{k:22s} {result[k]}" for k in SUMMARY_KEYS if k in result]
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
            f"(cpu efficiency {row['cpu_efficiency']:.3f}), peak RSS {row['peak_rss_mb']:.0f} MB"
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
