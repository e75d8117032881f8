"""``gaitopt experiment --dry-run``: what an experiment would cost, before it starts.

Calibration trials in this process, CPU time; no worker is started. The trials a
database already holds (an interrupted run, resumed) are counted as the engine
would reuse them, from a store opened read-only, and subtracted.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from gaitopt.cputime import cpu_clock
from gaitopt.experiments import schedule
from gaitopt.experiments.schedule import Machine, WallRange

if TYPE_CHECKING:
    from gaitopt.experiments.engine import RunPlan
    from gaitopt.experiments.store import Store


@dataclass(frozen=True)
class PlanEstimate:
    """What one run costs: all its trials, those already stored, and one trial's seconds.

    Attributes:
        trials: every trial of the run's protocol (search and re-evaluations).
        trial_s: CPU seconds of one calibration trial.
        sim_s: simulated seconds of one calibration trial.
        stored: how many of ``trials`` the database already holds.
    """

    run: str
    trials: int
    trial_s: float
    sim_s: float
    stored: int = 0

    @property
    def left(self) -> int:
        """Trials still to run."""
        return max(0, self.trials - self.stored)

    @property
    def core_s(self) -> float:
        """CPU seconds of all the run's trials."""
        return self.trials * self.trial_s

    @property
    def left_core_s(self) -> float:
        """CPU seconds of the trials still to run."""
        return self.left * self.trial_s


def stored_trials(store: Store, plan: RunPlan) -> int:
    """How many of ``plan``'s trials ``store`` holds: those a run would not run again.

    Counted as the engine resumes: the search trials of episodes 0..E-1, and the
    re-evaluations 0..R-1 of the K best of each finished episode (for the reference,
    0..E*K*R-1 of the hand-tuned gait). Episodes stored beyond E are not counted.
    Reads only.
    """
    info = next((r for r in store.runs() if r.name == plan.run), None)
    if info is None:
        return 0
    config, p = plan.config, plan.config.protocol
    if config.is_reference:
        search, episodes, repetitions = 0, 1, p.episodes * p.top_k * p.reevals
    else:
        search = sum(n for e, n in info.episode_trials.items() if e < p.episodes)
        episodes, repetitions = p.episodes, p.reevals
    if plan.search_only:
        return search
    done = store.reeval_fitness(plan.run)
    reevals = sum(
        (ind.individual, rep) in done
        for ind in store.individuals(plan.run)
        if ind.episode < episodes
        for rep in range(repetitions)
    )
    return search + reevals


def _calibration_key(objective: Any) -> Any:
    trial = getattr(objective, "trial", None)
    return (type(objective).__name__, trial) if trial is not None else objective


def estimate_plans(
    plans: Sequence[Any],
    *,
    stored: Sequence[int] | None = None,
    calibration_trials: int = 2,
    progress: Callable[[int, int], None] | None = None,
) -> list[PlanEstimate]:
    """Time ``calibration_trials`` trials of each plan's start gait in this process (CPU s).

    ``stored``: per plan, its trials already stored (:func:`stored_trials`); None,
    nothing stored. ``progress(done, total)`` is called before the first calibration
    trial and after each (total: the trials the distinct settings need).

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
    starts = []
    for plan in plans:
        # the hand-tuned start gait even for a search that starts at random: a random
        # gait falls within a second, the walking gaits the search finds do not
        x0 = start_vector(dataclasses.replace(plan.config, start="hand-tuned"))
        x = (np.full(plan.objective.n_dims, 0.5) if x0 is None else x0).tolist()
        # the start is the base gait itself (up to rounding): one calibration per base
        key = (_calibration_key(plan.objective), getattr(plan.objective, "base", None) or tuple(x))
        starts.append((x, key))
    total = len({key for _, key in starts}) * calibration_trials
    done = 0
    if progress is not None:
        progress(done, total)
    out = []
    for plan, n_stored, (x, key) in zip(plans, stored or [0] * len(plans), starts, strict=True):
        if key not in cache:
            walls, sims = [], []
            for seed in range(calibration_trials):
                start = cpu_clock()
                outcome = plan.objective(x, seed)
                walls.append(cpu_clock() - start)
                sims.append(float(outcome.get("time_s", 0.0)))
                done += 1
                if progress is not None:
                    progress(done, total)
            cache[key] = calibrated_trial_s(walls, sims), float(np.mean(sims))
        trial_s, sim_s = cache[key]
        out.append(PlanEstimate(plan.run, plan.total_trials, trial_s, sim_s, n_stored))
    return out


def calibrated_trial_s(cpu_s: Sequence[float], sim_s: Sequence[float]) -> float:
    """CPU seconds of a trial as long as the calibration trials' mean (s).

    The best rate (CPU s per simulated second) counts, as in the benchmarks: a
    calibration trial that paid for the model's compilation or ran in a slow
    moment of the machine does not inflate the estimate. Trials that simulated
    nothing fall back to their mean CPU time.
    """
    rates = [c / s for c, s in zip(cpu_s, sim_s, strict=True) if s > 0]
    if not rates:
        return float(np.mean(cpu_s))
    return min(rates) * float(np.mean(sim_s))


def format_estimate(
    estimates: Sequence[PlanEstimate],
    machine: Machine,
    wall: WallRange,
) -> str:
    """The dry run's table, its total and what is left, as a range of wall time.

    ``wall``: the whole experiment's range (:func:`gaitopt.experiments.schedule.
    wall_range`); what is left gets the same range scaled by its share of the CPU time.
    """
    width = max([28, *(len(e.run) for e in estimates)])  # overridden runs have long names
    lines = [
        f"{'run':{width}s} {'trials':>8s} {'stored':>8s} {'left':>8s} {'s/trial':>8s} "
        f"{'sim s':>7s} {'core-h left':>11s}"
    ]
    for e in estimates:
        lines.append(
            f"{e.run:{width}s} {e.trials:8d} {e.stored:8d} {e.left:8d} {e.trial_s:8.3f} "
            f"{e.sim_s:7.1f} {e.left_core_s / 3600:11.2f}"
        )
    total = sum(e.trials for e in estimates)
    total_core_s = sum(e.core_s for e in estimates)
    left = sum(e.left for e in estimates)
    left_core_s = sum(e.left_core_s for e in estimates)
    part = left_core_s / total_core_s if total_core_s > 0 else 0.0
    lines.append(
        f"total: {total} trials, {total_core_s / 3600:.2f} core-hours; "
        f"{_span(wall.quiet_s, wall.loaded_s)} on {machine.workers} worker(s)"
    )
    lines.append(
        f"left: {left} trials, {left_core_s / 3600:.2f} core-hours; "
        f"{_span(wall.quiet_s * part, wall.loaded_s * part)}"
    )
    side = (
        f"; trials side by side cost 1/{machine.side_by_side:.2f} of the CPU (docs/BENCHMARKS.md)"
        if machine.side_by_side < 1
        else ""
    )
    lines += [
        f"assumed: {machine.cores} core(s); trials as long as the hand-tuned gait's "
        "(faster gaits and falls are cheaper)",
        f"  low: nothing else running, {machine.parallel} trial(s) at a time, the batches "
        f"as the optimisers ask them (they keep the workers {100 * wall.busy:.0f} % busy)",
        f"  high: the same at the load now ({machine.load:.1f}, the highest of the 1-, 5- and "
        f"15-minute averages): a worker "
        f"gets {machine.share:.2f} of a core{side}; {schedule.START_S:g} s start-up, "
        f"{schedule.DRIVER_S_PER_TRIAL * 1000:g} ms of the driver per trial",
        "(CPU time of calibration trials in this process; the trials already stored in "
        "the database are not run again; nothing was written)",
    ]
    return "\n".join(lines)


def _span(low_s: float, high_s: float) -> str:
    """``about 56 s to 4 min``; one figure where both round alike."""
    low, high = _duration(low_s), _duration(high_s)
    return f"about {low}" if low == high else f"about {low} to {high}"


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"
