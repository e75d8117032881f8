"""race-cma's successor on the gait: race-cma2 at 200 trials, read against the fair group.

race-cma2 (:data:`gaitopt.optim.race_cma.PRESETS`) was designed on synthetic problems
only. The ``successor`` group (src/gaitopt/experiments/configs/successor.toml) runs it
under the ``fair`` group's conditions (:mod:`gaitopt.report.fair`: P1, Fig. 2's trial,
the hand-tuned gait as the start, 200 trials, 10 episodes, K = R = 10) on seeds of its
own, and reads its episodes against the fair group's.

The test, fixed with the configuration before its first trial:

- the value of an episode: the mean of the R = 10 re-evaluations of its
  recommendation after 200 trials (``gaitopt reevaluate --group successor``);
- two-sided exact Mann-Whitney U tests of race-cma2's 10 episode values against
  ``fair-race-cma``'s (S1) and against each paper method of the fair group (S2 to
  S7), Holm over the seven, at :data:`gaitopt.report.stats.ALPHA`;
- per pair: *race-cma2 ahead*, *race-cma2 behind* or *level*, as in the fair group;
- overall: *race-cma2 leads* where it is ahead of all six paper methods,
  *race-cma2 behind* where any paper method is ahead of it, *not shown to lead*
  otherwise; S1 says on its own whether it hands over better gaits than race-cma.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from gaitopt.report import fair
from gaitopt.report.team import TeamEntry

GROUP = "successor"
"""The group of the run (src/gaitopt/experiments/configs/successor.toml)."""

OWN = "successor-race-cma2"
"""race-cma2's configuration in the group."""

LABEL = "race-cma2"
"""Its name in the readings."""

OTHERS: tuple[tuple[str, str, str], ...] = (
    ("S1", fair.GROUP, fair.OWN),
    *((f"S{i + 2}", fair.GROUP, name) for i, (_, name) in enumerate(fair.OTHERS)),
)
"""(key, group, configuration) of each reading, in the page's order; Holm runs over all."""

HEADING = "race-cma2 on the gait (group successor)"
"""The page's heading of the group's section."""

NOTE = (
    f"Asked before its run (group {GROUP}, new seeds): race-cma2 told {fair.AT_TRIALS} "
    "trials and started from the hand-tuned gait, as every method of the fair group. "
    "Two-sided exact Mann-Whitney U tests of its episode values (the mean of the R "
    "re-evaluations of each episode's recommendation) against race-cma's (S1) and each "
    f"paper method's (S2 to S7) of the fair group, Holm over the seven, at {fair.ALPHA}; "
    "race-cma2 leads where it is ahead of all six paper methods. Level means no "
    "difference found, not equivalence."
)


def pairs(entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]) -> list[fair.Pair]:
    """S1 to S7, tested and read; ``episodes`` as in :func:`gaitopt.report.fair.pairs`
    (both groups' runs)."""
    return fair.compare((GROUP, OWN), OTHERS, entries, episodes, label=LABEL)


def overall(rows: Sequence[fair.Pair]) -> str:
    """Against the paper methods (S2 to S7): ``race-cma2 leads``, ``race-cma2
    behind``, ``not shown to lead`` or ``no verdict yet``."""
    readings = [r.reading for r in rows if r.other != fair.OWN]
    if not readings or "no verdict yet" in readings:
        return "no verdict yet"
    if f"{LABEL} behind" in readings:
        return f"{LABEL} behind"
    if all(r == f"{LABEL} ahead" for r in readings):
        return f"{LABEL} leads"
    return "not shown to lead"


def section(entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]) -> str:
    """The page's section: heading, the pairs, the verdicts, :data:`NOTE`."""
    rows = pairs(entries, episodes)
    [against_race_cma] = [r for r in rows if r.other == fair.OWN]
    verdicts = (
        f"Against race-cma (S1): **{against_race_cma.reading}**. "
        f"Against the paper methods (S2 to S7): **{overall(rows)}**."
    )
    body = fair.table(rows, label=LABEL, other="the other", family="seven", verdict=False)
    return "\n\n".join([f"## {HEADING}", body, verdicts, NOTE])
