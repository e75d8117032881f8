"""What each run of a study cost, and how fast its best gait walks: the page's runs table.

A row per run: episodes done of planned, trials stored, falls among the protocol's
re-evaluations, core-hours (its trials' own wall times added up), wall time while any
of its trials ran, the best individual's re-evaluated mean and its speed in cm/s, and
(where ``gaitopt reevaluate`` ran) its extra trials and core-hours; then a line per
group with its totals. Nothing here reads a database: ``gaitopt findings`` (cli)
passes the runs (:class:`gaitopt.report.data.RunData`) and the extra re-evaluations'
sizes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from gaitopt.report import data as rdata


def format_number(value: float | None, digits: int = 3) -> str:
    """``value`` to ``digits`` decimals, or ``–`` where it is missing or not finite."""
    return "–" if value is None or not np.isfinite(value) else f"{value:.{digits}f}"


@dataclass(frozen=True)
class RunCost:
    """One run's size, cost and best gait.

    Attributes:
        group, configuration, run: names.
        episodes_done, episodes_planned: of the protocol's E.
        trials: search trials and re-evaluations stored.
        reeval_falls: re-evaluations in which the robot fell, of ``reevals``.
        reevals: the protocol's re-evaluations stored.
        core_hours: the trials' own wall times added up (on whatever worker), in hours.
        busy_h: wall time while at least one of its trials ran, in hours (pauses
            between working sessions left out; its runs share the workers with the
            other runs of its group).
        best_mean: the best individual's re-evaluated mean fitness.
        best_speed_cmps: the median average speed of its re-evaluations (cm/s; None
            for a synthetic problem).
        reference: no search (the hand-tuned gait): it has no episodes.
    """

    group: str
    configuration: str
    run: str
    episodes_done: int
    episodes_planned: int
    trials: int
    reeval_falls: int
    reevals: int
    core_hours: float
    busy_h: float
    best_mean: float | None
    best_speed_cmps: float | None
    reference: bool = False


def best_speed_cmps(run: rdata.RunData) -> float | None:
    """Median average speed (cm/s) of the re-evaluations of the run's best individual."""
    best = run.result.best
    if best is None:
        return None
    speeds = [
        t.speed_mps
        for t in run.reevals
        if t.individual == best.individual and t.speed_mps is not None
    ]
    return 100.0 * float(np.median(speeds)) if speeds else None


def run_costs(experiments: Sequence[rdata.Experiment]) -> list[RunCost]:
    """A :class:`RunCost` per run, experiments and runs in their order."""
    out = []
    for e in experiments:
        for r in e.runs:
            out.append(
                RunCost(
                    e.name,
                    r.configuration,
                    r.name,
                    r.episodes_done,
                    r.episodes_planned,
                    r.n_search + len(r.reevals),
                    sum(t.fell for t in r.reevals),
                    len(r.reevals),
                    r.trial_seconds / 3600.0,
                    rdata.busy_seconds(r.spans) / 3600.0,
                    r.result.best_mean,
                    best_speed_cmps(r),
                    r.is_reference,
                )
            )
    return out


def costs_table(
    experiments: Sequence[rdata.Experiment],
    extra: Mapping[str, tuple[int, float]] | None = None,
) -> str:
    """The runs' sizes, cost and best gait (markdown), with each group's total.

    A group's wall time is the time while any of its trials ran. ``extra``: by run
    name, the trials of ``gaitopt reevaluate`` and their wall seconds added up; where
    any run has some, a last column gives them (trials, core-hours), which the other
    columns leave out.
    """
    costs = run_costs(experiments)
    extra = {k: v for k, v in (extra or {}).items() if v[0]}
    tail = " gaitopt reevaluate: trials, core-hours |" if extra else ""
    lines = [
        "| group | configuration | episodes | trials | falls in the re-evaluations "
        "| core-hours, wall (h) | best individual: mean fitness, speed (cm/s) |" + tail,
        "|---|---|---|---|---|---|---|" + ("---|" if extra else ""),
    ]

    def extra_cell(n: int, seconds: float) -> str:
        return f" {n}, {seconds / 3600.0:.2f} |" if n else " – |"

    for c in costs:
        episodes = "no search" if c.reference else f"{c.episodes_done}/{c.episodes_planned}"
        lines.append(
            f"| {c.group} | {c.configuration} | {episodes} | "
            f"{c.trials} | {c.reeval_falls} of {c.reevals} | {c.core_hours:.2f}, "
            f"{c.busy_h:.2f} | {format_number(c.best_mean)}, "
            f"{format_number(c.best_speed_cmps, 1)} |"
            + (extra_cell(*extra.get(c.run, (0, 0.0))) if extra else "")
        )
    for e in experiments:
        mine = [c for c in costs if c.group == e.name]
        busy = rdata.busy_seconds([s for r in e.runs for s in r.spans]) / 3600.0
        added = [extra.get(c.run, (0, 0.0)) for c in mine]
        lines.append(
            f"| {e.name} | **all** | | {sum(c.trials for c in mine)} | | "
            f"{sum(c.core_hours for c in mine):.2f}, {busy:.2f} | |"
            + (extra_cell(sum(n for n, _ in added), sum(t for _, t in added)) if extra else "")
        )
    return "\n".join(lines)
