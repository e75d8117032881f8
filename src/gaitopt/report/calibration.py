"""Is race-cma as sure as it says? Its estimate's standard error against what its
recommended gait does when re-evaluated (a section of ``gaitopt findings``).

race-cma is the one optimiser whose recommendation comes with a standard error
(``Recommendation.std_error``); the store keeps the estimate (``chosen_mean``) but not
the error, so each episode's optimiser is rebuilt by replaying its stored trials
(``gaitopt.experiments.reevaluate.replay``, the replay of ``gaitopt reevaluate``,
checked vector by vector) up to the n at which its recommendation was re-evaluated.
Per episode, with E the estimate, SE its standard error and m, s the mean and
standard deviation of the R re-evaluations (fresh seeds):

    d = E - m,    z = d / sqrt(SE^2 + s^2 / R)

An honest standard error puts |z| <= 1.96 in about 95 % of the episodes. The mean of
d is the estimate's bias (m is unbiased); the median of d is not: a gait that falls
in a few percent of its trials walks in all R re-evaluations of most episodes, so the
median episode's m lies above the gait's expected fitness. Replay only: no trial is
simulated.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

METHOD = "race-cma"
"""The optimiser whose recommendations carry a standard error."""
Z_95 = 1.96
HEADING = "How sure race-cma says it is (its standard error against the re-evaluations)"
NOTE = (
    "Per episode: E, race-cma's own estimate of its recommendation's fitness after the "
    "trials read, with its standard error SE (the episode's optimiser rebuilt by "
    "replaying its stored trials); m and s, the mean and standard deviation of the R "
    "re-evaluations of that gait; z = (E - m) / sqrt(SE^2 + s^2/R). An honest error "
    "puts about 95 % of the episodes within 1.96. The mean of E - m is the estimate's "
    "bias (with the standard error of that mean over the episodes); its median leans "
    "negative by the re-evaluations' doing: a gait that falls in a few percent of its "
    "trials walks in all R re-evaluations of most episodes. E minus the plain mean of "
    "the recommended gait's own search trials is what the fall model adds to them (its "
    "prior charges a gait that never fell a fraction of a fall); the last column counts "
    "the falls in those trials and in the re-evaluations."
)


@dataclass(frozen=True)
class EpisodeCheck:
    """One episode's recommendation: its standard error SE, d = E - m and z; and what
    its estimate rests on: ``shift`` = E minus the plain mean of the recommended vector's
    own search trials (what the fall model and its prior add), and the falls among
    those ``trials`` and among the ``reevals`` re-evaluations."""

    std_error: float
    error: float
    z: float
    shift: float = math.nan
    trial_falls: int = 0
    trials: int = 0
    reeval_falls: int = 0
    reevals: int = 0


@dataclass(frozen=True)
class Calibration:
    """The episodes of one run whose recommendation after ``at_trials`` was re-evaluated."""

    run: str
    at_trials: int
    episodes: tuple[EpisodeCheck, ...]

    @property
    def inside(self) -> int:
        """Episodes with |z| <= 1.96."""
        return sum(abs(e.z) <= Z_95 for e in self.episodes)


def episode_check(estimate: float, std_error: float, values: Sequence[float]) -> EpisodeCheck:
    """Compare an estimate E +- SE with the R re-evaluations ``values`` of its vector.

    z is +-inf where both errors are 0 and E differs from their mean (sure and wrong).
    """
    if not values:
        raise ValueError("no re-evaluations to compare the estimate with")
    m = statistics.fmean(values)
    s = statistics.stdev(values) if len(values) > 1 else 0.0
    d = float(estimate) - m
    both = math.hypot(float(std_error), s / math.sqrt(len(values)))
    if both > 0:
        z = d / both
    else:
        z = 0.0 if d == 0 else math.copysign(math.inf, d)
    return EpisodeCheck(float(std_error), d, z)


def calibrations(store: Any, runs: Sequence[str] | None = None) -> list[Calibration]:
    """Every race-cma run of ``store`` (or of ``runs``) with re-evaluated
    recommendations, a :class:`Calibration` per n at which they were re-evaluated.

    Raises:
        ReplayError: the replay differs from a stored run (its code changed).
    """
    from gaitopt.experiments.engine import ReplayError, same_request
    from gaitopt.experiments.reevaluate import RECOMMENDED, recommendations, target
    from gaitopt.experiments.schema import counts_as_fall

    def falls(rows: Sequence[Any]) -> int:
        return sum(counts_as_fall(r.outcome.get("fell"), r.outcome.get("reason")) for r in rows)

    out = []
    for info in store.runs():
        if info.identity.get("optimizer", {}).get("method") != METHOD:
            continue
        if runs is not None and info.name not in runs:
            continue
        extra = store.extra_reevals(info.name, kind=RECOMMENDED)
        if not extra:
            continue
        plan = target(store, info)
        if plan is None:
            continue
        at_trials = sorted({r.at_trials for r in extra})
        checks: dict[int, list[EpisodeCheck]] = {n: [] for n in at_trials}
        for episode in plan.episodes:
            rows = [r for r in extra if r.episode == episode]
            if not rows:
                continue
            best = store.episode_best(info.name, episode)
            trials = store.search_trials(info.name, episode)
            found = recommendations(
                plan.plan.config,
                episode,
                trials,
                None if best is None else best[0],
                sorted({r.at_trials for r in rows}),
                where=f"run {info.name!r}, episode {episode + 1}",
            )
            for n, choice in found.items():
                mine = [r for r in rows if r.at_trials == n]
                if not all(same_request(r.x, choice.x) for r in mine):
                    raise ReplayError(
                        f"run {info.name!r}, episode {episode + 1}, {n} trials: the "
                        "replayed recommendation is not the stored one"
                    )
                estimate = choice.mean if choice.mean is not None else math.nan
                own = [t for i, t in trials.items() if i < n and same_request(t.x, choice.x)]
                check = episode_check(estimate, choice.std_error or 0.0, [r.fitness for r in mine])
                checks[n].append(
                    replace(
                        check,
                        shift=estimate - statistics.fmean(t.fitness for t in own)
                        if own
                        else math.nan,
                        trial_falls=falls(own),
                        trials=len(own),
                        reeval_falls=falls(mine),
                        reevals=len(mine),
                    )
                )
        out += [Calibration(info.name, n, tuple(c)) for n, c in checks.items() if c]
    return out


def mean_error(values: Sequence[float]) -> float:
    """The standard error of the mean of ``values`` (0 for a single value)."""
    if len(values) < 2:
        return 0.0
    return statistics.stdev(values) / math.sqrt(len(values))


def _mean_or_dash(values: Sequence[float]) -> str:
    finite = [v for v in values if math.isfinite(v)]
    return f"{statistics.fmean(finite):+.3f}" if finite else "-"


def table(rows: Sequence[Calibration]) -> str:
    """The markdown table: a row per (run, trials read)."""
    lines = [
        "| run | trials read | episodes | median SE | E - m: mean +- its standard error, "
        "median | within 1.96 | median z | E - its trials' mean: mean "
        "| falls: in its trials, in the re-evaluations |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        eps = row.episodes
        errors = [e.error for e in eps]
        lines.append(
            f"| {row.run} | {row.at_trials} | {len(eps)} "
            f"| {statistics.median(e.std_error for e in eps):.3f} "
            f"| {statistics.fmean(errors):+.3f} +- {mean_error(errors):.3f}, "
            f"{statistics.median(errors):+.3f} "
            f"| {row.inside}/{len(eps)} | {statistics.median(e.z for e in eps):+.2f} "
            f"| {_mean_or_dash([e.shift for e in eps])} "
            f"| {sum(e.trial_falls for e in eps)} of {sum(e.trials for e in eps)}, "
            f"{sum(e.reeval_falls for e in eps)} of {sum(e.reevals for e in eps)} |"
        )
    return "\n".join(lines)
