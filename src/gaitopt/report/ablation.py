"""Which of race-cma2's three changes makes its 200-trial gait: race-cma2 with one taken out.

race-cma2 (:data:`gaitopt.optim.race_cma.PRESETS`) is race-cma with three changes: a
first step of 0.2 / sqrt(N), a mean rate of 0.7 and a radial term in the fall model.
The group ``successor-ablation``
(src/gaitopt/experiments/configs/successor-ablation.toml) runs race-cma2 with one of
them taken out at a time, under the ``successor`` group's conditions (200 trials from
the hand-tuned gait, 10 episodes, new seeds), and reads each against the successor
group's race-cma2.

The test, fixed with the configuration before its first trial:

- the value of an episode: the mean of the R = 10 re-evaluations of its
  recommendation at 200 trials (``gaitopt reevaluate --group successor-ablation``);
- two-sided exact Mann-Whitney U tests of race-cma2's 10 episode values against each
  variant's 10 (A1 to A3), Holm over the three, at :data:`gaitopt.report.stats.ALPHA`;
- per variant: *race-cma2 ahead* (the change the variant lacks matters for the gait),
  *race-cma2 behind* (the gait is better without it) or *level* (not shown to matter,
  which is not: shown not to matter).

The group ``successor-first-step`` (successor-first-step.toml, fixed after that
result and before its own first trial) runs race-cma with race-cma2's first step
alone under the same conditions: two-sided exact U tests of its 10 episode values
against race-cma2's (group successor, F1) and race-cma's (group fair, F2), Holm over
the two; level with race-cma2 and ahead of race-cma: the first step alone gives
race-cma2's gait.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from gaitopt.report import fair, successor
from gaitopt.report.team import TeamEntry

GROUP = "successor-ablation"
"""The group of the three variants."""

VARIANTS: tuple[tuple[str, str, str], ...] = (
    ("A1", "ablation-no-first-step", "the first step 0.2 / sqrt(N)"),
    ("A2", "ablation-no-mean-rate", "the mean rate 0.7"),
    ("A3", "ablation-no-radial", "the fall model's radial term"),
)
"""(key, configuration, the change it lacks) of each variant, the page's order."""

FIRST_STEP_GROUP = "successor-first-step"
"""The group of race-cma with race-cma2's first step alone."""
FIRST_STEP = "first-step-only"
FIRST_STEP_LABEL = "the first step alone"
"""Its configuration and its name in the readings."""
GROUPS = (GROUP, FIRST_STEP_GROUP)
"""The groups this module reads."""

HEADING = "Which of race-cma2's changes makes its gait (group successor-ablation)"
"""The page's heading of the group's section."""

NOTE = (
    "Asked before its runs (new seeds): race-cma2 with one of its three changes taken out "
    "at a time, told 200 trials from the hand-tuned gait, 10 episodes each, read against "
    "the successor group's race-cma2. Two-sided exact Mann-Whitney U tests of the episode "
    "values (the mean of the R re-evaluations of each episode's recommendation), Holm over "
    f"the three, at {fair.ALPHA}. race-cma2 ahead of a variant: the change it lacks "
    "matters for the gait; level: not shown to matter, not shown not to."
)


def pairs(entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]) -> list[fair.Pair]:
    """race-cma2 (group successor) against each variant, tested and read; ``episodes`` as
    in :func:`gaitopt.report.fair.pairs` (every group's runs)."""
    return fair.compare(
        (successor.GROUP, successor.OWN),
        [(key, GROUP, name) for key, name, _ in VARIANTS],
        entries,
        episodes,
        label=successor.LABEL,
        at_trials=successor.AT_200.at_trials,
    )


def mattering(rows: Sequence[fair.Pair]) -> str:
    """In words, which changes the test shows to matter (race-cma2 ahead of the variant
    without them), which it shows to cost, and which it cannot tell."""
    lacks = {name: change for _, name, change in VARIANTS}
    ahead = [lacks[r.other] for r in rows if r.reading == f"{successor.LABEL} ahead"]
    behind = [lacks[r.other] for r in rows if r.reading == f"{successor.LABEL} behind"]
    if any(r.reading == "no verdict yet" for r in rows):
        return "no verdict yet (a variant's runs are not all in)"
    parts = []
    if ahead:
        parts.append("shown to matter: " + ", ".join(ahead))
    if behind:
        parts.append("the gait is better without: " + ", ".join(behind))
    if not parts:
        return "no change shown to matter on its own"
    return "; ".join(parts)


FIRST_STEP_NOTE = (
    "Asked before its runs (new seeds), after the variants' result: race-cma with "
    "race-cma2's first step 0.2 / sqrt(N) alone, told 200 trials from the hand-tuned "
    "gait, 10 episodes, against race-cma2 (group successor, F1) and race-cma (group "
    f"fair, F2); exact U tests as above, Holm over the two, at {fair.ALPHA}."
)


def first_step_pairs(
    entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]
) -> list[fair.Pair]:
    """The first step alone against race-cma2 (F1) and race-cma (F2), tested and read."""
    return fair.compare(
        (FIRST_STEP_GROUP, FIRST_STEP),
        [("F1", successor.GROUP, successor.OWN), ("F2", fair.GROUP, fair.OWN)],
        entries,
        episodes,
        label=FIRST_STEP_LABEL,
        at_trials=successor.AT_200.at_trials,
    )


def first_step_verdict(rows: Sequence[fair.Pair]) -> str:
    """In words: whether the first step alone gives race-cma2's gait (level with
    race-cma2 and ahead of race-cma), and if not, what the two tests say."""
    by_key = fair.readings_by_key(rows)
    if by_key is None:
        return fair.NOT_ALL_IN
    if by_key["F1"] == "level" and by_key["F2"] == f"{FIRST_STEP_LABEL} ahead":
        return "the first step alone gives race-cma2's gait (level with it, ahead of race-cma)"
    f1, f2 = (fair.relation(by_key[k], FIRST_STEP_LABEL) for k in ("F1", "F2"))
    return f"not shown to give race-cma2's gait: {f1} race-cma2, {f2} race-cma"


def section(entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]) -> str:
    """The page's section: heading, the three pairs, what they show, :data:`NOTE`; then,
    once the group successor-first-step has a run, its two pairs and verdict."""
    rows = pairs(entries, episodes)
    body = fair.table(
        rows, label=successor.LABEL, other="the variant", family="three", verdict=False
    )
    parts = [f"## {HEADING}", body, f"**{mattering(rows)}**.", NOTE]
    if FIRST_STEP in episodes:
        alone = first_step_pairs(entries, episodes)
        parts += [
            f"### The first step alone (group {FIRST_STEP_GROUP})",
            fair.table(
                alone, label=FIRST_STEP_LABEL, other="the other", family="two", verdict=False
            ),
            f"**{first_step_verdict(alone)}**.",
            FIRST_STEP_NOTE,
        ]
    return "\n\n".join(parts)
