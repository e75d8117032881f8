"""The feedback ablation: one gait, many seeds, each feedback switched on and off.

``gaitopt ablation --seeds 50`` runs the hand-tuned gait with both feedbacks, gyro
only, phase reset only and neither, on the same seeds (so the same disturbances),
and reports the fall rate and speeds of each variant.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from gaitopt.definition.trial import TrialDefinition
from gaitopt.params import GaitParams
from gaitopt.sim.trial import TrialOutcome, run_trial

VARIANTS: dict[str, tuple[bool, bool]] = {
    "both": (True, True),
    "gyro only": (True, False),
    "phase reset only": (False, True),
    "neither": (False, False),
}
"""Name -> (gyro feedback, phase reset): Sec. V's two mechanisms."""

STEP_VARIANTS: dict[str, tuple[bool, bool, bool]] = {
    "all three": (True, True, True),
    "Sec. V's two": (True, True, False),
    "step adjustment only": (False, False, True),
    "none": (False, False, False),
}
"""Name -> (gyro feedback, phase reset, step adjustment): with the step adjustment,
whose gains are the gait's ``k_step_p`` and ``k_step_r`` (0 in the hand-tuned gait)."""


@dataclass(frozen=True)
class VariantSummary:
    """One variant over all seeds. Speeds in m/s."""

    name: str
    trials: int
    reached: int
    falls: int
    timeouts: int
    mean_fitness: float
    median_speed_mps: float
    median_speed_reached_mps: float
    median_top_speed_mps: float

    @property
    def fall_rate(self) -> float:
        return self.falls / self.trials


def _run(args: tuple[GaitParams, TrialDefinition, int]) -> TrialOutcome:
    return run_trial(*args)


def summarise(name: str, outcomes: list[TrialOutcome]) -> VariantSummary:
    reached = [o for o in outcomes if o.reached]
    return VariantSummary(
        name=name,
        trials=len(outcomes),
        reached=len(reached),
        falls=sum(o.fell for o in outcomes),
        timeouts=sum(o.reason == "timeout" for o in outcomes),
        mean_fitness=float(np.mean([o.fitness for o in outcomes])),
        median_speed_mps=float(np.median([o.speed_mps for o in outcomes])),
        median_speed_reached_mps=(
            float(np.median([o.speed_mps for o in reached])) if reached else float("nan")
        ),
        median_top_speed_mps=float(np.median([o.top_speed_mps for o in outcomes])),
    )


def run_ablation(
    params: GaitParams,
    seeds: range,
    *,
    settings: TrialDefinition = TrialDefinition(),
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    variants: dict[str, tuple[bool, ...]] | None = None,
) -> tuple[list[VariantSummary], dict[str, list[TrialOutcome]]]:
    """Run every variant on every seed; returns summaries and the raw outcomes.

    ``variants``: name -> (gyro, reset) or (gyro, reset, step); default
    :data:`VARIANTS` (the step adjustment as in ``settings``).
    """
    variants = VARIANTS if variants is None else variants
    jobs = []
    for name, switches in variants.items():
        gyro, reset, *step = switches
        s = dataclasses.replace(
            settings,
            gyro_feedback=gyro,
            phase_reset=reset,
            step_feedback=step[0] if step else settings.step_feedback,
        )
        jobs.extend((name, (params, s, seed)) for seed in seeds)
    own = executor is None
    pool = executor or ProcessPoolExecutor(max_workers=os.cpu_count() or 1)
    try:
        results: dict[str, list[TrialOutcome]] = {name: [] for name in variants}
        futures = [(name, pool.submit(_run, job)) for name, job in jobs]
        for done, (name, fut) in enumerate(futures, start=1):
            results[name].append(fut.result())
            if progress is not None:
                progress(done, len(futures))
    finally:
        if own:
            pool.shutdown()
    return [summarise(name, results[name]) for name in variants], results


def format_table(summaries: list[VariantSummary]) -> str:
    """A Markdown table of the summaries."""
    lines = [
        "| feedback | trials | reached 4.5 m | falls | timeouts | mean fitness "
        "| median speed (cm/s) | median speed, reached (cm/s) | median top speed (cm/s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        lines.append(
            f"| {s.name} | {s.trials} | {s.reached} | {s.falls} ({100 * s.fall_rate:.0f}%) "
            f"| {s.timeouts} | {s.mean_fitness:.3f} | {100 * s.median_speed_mps:.1f} "
            f"| {100 * s.median_speed_reached_mps:.1f} | {100 * s.median_top_speed_mps:.1f} |"
        )
    return "\n".join(lines)
