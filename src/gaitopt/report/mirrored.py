"""race-cma3 on the gait: does race-cma2 with mirrored candidates hand over a better gait?

race-cma3 (:data:`gaitopt.optim.race_cma.PRESETS`) is race-cma2 with its candidates
drawn in mirrored pairs and only the better of each pair selectable. It was designed
on the first four held-out synthetic suites and read on a fifth
(docs/optimizers-measured.md). The group ``successor-mirrored``
(src/gaitopt/experiments/configs/successor-mirrored.toml) runs it under the
``successor`` group's conditions (200 trials from the hand-tuned gait, 10 episodes,
new seeds).

The test, fixed with the configuration before its first trial:

- the value of an episode: the mean of the R = 10 re-evaluations of its
  recommendation at 200 trials (``gaitopt reevaluate --group successor-mirrored``);
- two-sided exact Mann-Whitney U tests of race-cma3's 10 episode values against
  race-cma2's 10 (group successor, M1) and race-cma's 10 (group fair, M2), Holm over
  the two, at :data:`gaitopt.report.stats.ALPHA`;
- the verdict is M1's: *race-cma3 ahead* (the mirrored candidates give a better
  gait), *race-cma3 behind* (race-cma2's gait is better) or *level* (not shown to
  differ, which is not: shown equal); M2 places it against the default.

The group ``confirm-mirrored`` (confirm-mirrored.toml, fixed after that result and
before its own first trial) asks M1 again on episodes of its own, both presets side
by side, 20 episodes each: one two-sided exact U test (C1), alpha as above; race-cma3
behind: the mirrored candidates cost on the gait.
"""

from __future__ import annotations

from gaitopt.report import fair, successor

GROUP = "successor-mirrored"
"""The group of race-cma3 on the gait."""
OWN = "successor-race-cma3"
LABEL = "race-cma3"
"""Its configuration and its name in the readings."""
CONFIRM_GROUP = "confirm-mirrored"
CONFIRM_OWN = "confirm-race-cma3-200"
CONFIRM_OTHER = "confirm-race-cma2-200"
"""The group that asks M1 again, and its two configurations."""
GROUPS = (GROUP, CONFIRM_GROUP)
"""The groups this module reads."""

HEADING = "race-cma3 on the gait (group successor-mirrored)"
"""The page's heading of the group's section."""

NOTE = (
    "Asked before its runs (new seeds): race-cma3 (race-cma2 with mirrored candidates and "
    "pairwise selection), told 200 trials from the hand-tuned gait, 10 episodes, against "
    "race-cma2 (group successor, M1) and race-cma (group fair, M2). Two-sided exact "
    "Mann-Whitney U tests of the episode values (the mean of the R re-evaluations of each "
    f"episode's recommendation), Holm over the two, at {fair.ALPHA}. Level: not shown to "
    "differ, not shown equal."
)


CONFIRM = fair.Reread(
    key="C1",
    group=CONFIRM_GROUP,
    own=CONFIRM_OWN,
    other=CONFIRM_OTHER,
    label=LABEL,
    other_label="race-cma2",
    readings={
        f"{LABEL} behind": "the mirrored candidates cost on the gait: race-cma2's gait is better",
        f"{LABEL} ahead": "the mirrored candidates give a better gait than race-cma2's",
        "level": "no difference found between race-cma3's and race-cma2's gaits",
    },
    note=(
        "Asked before its runs (new seeds), after M1's result: race-cma3 and race-cma2 side "
        "by side under the same conditions, 20 episodes each; one two-sided exact "
        f"Mann-Whitney U test of their episode values, at {fair.ALPHA}."
    ),
    at_trials=successor.AT_200.at_trials,
)
"""C1: M1 asked again (group confirm-mirrored)."""

READ = fair.TwoPairRead(
    heading=HEADING,
    group=GROUP,
    own=OWN,
    label=LABEL,
    first=("M1", successor.GROUP, successor.OWN),
    second=("M2", fair.GROUP, fair.OWN),
    second_other="race-cma",
    readings={
        f"{LABEL} ahead": "the mirrored candidates give a better gait than race-cma2's",
        f"{LABEL} behind": "race-cma2's gait is better than race-cma3's",
        "level": "not shown to differ from race-cma2's gait",
    },
    note=NOTE,
    confirm=CONFIRM,
    at_trials=successor.AT_200.at_trials,
)
"""race-cma3 against race-cma2 (M1) and race-cma (M2); the verdict is M1's reading (what
the mirrored candidates do to race-cma2's gait), M2 places race-cma3 against race-cma."""
pairs = READ.pairs
verdict = READ.verdict
section = READ.section
confirm_pairs = CONFIRM.pairs
confirm_verdict = CONFIRM.verdict
