"""race-cma5 on the gait: does a wide first step, narrowed where it falls, hand over a
better gait?

race-cma5 (:data:`gaitopt.optim.race_cma.PRESETS`) is race-cma4 begun with steps of
expected length 0.3 instead of 0.2, narrowed to 0.2 when in one of the first six
generations its candidates fall clearly more often than the mean. It was designed on
the first four held-out synthetic suites and read blind on an eleventh
(docs/optimizers-measured.md). The group ``successor-wide``
(src/gaitopt/experiments/configs/successor-wide.toml) runs it under the
``confirm-lookahead`` group's conditions (200 trials from the hand-tuned gait, new
seeds), 20 episodes.

The test, fixed with the configuration before its first trial:

- the value of an episode: the mean of the R = 10 re-evaluations of its
  recommendation at 200 trials (``gaitopt reevaluate --group successor-wide``);
- two-sided exact Mann-Whitney U tests of race-cma5's 20 episode values against
  race-cma2's 30 (group confirm-lookahead, W1) and race-cma4's 30 (the same group, W2),
  Holm over the two, at :data:`gaitopt.report.stats.ALPHA`;
- the verdict is W1's: *race-cma5 ahead* (a better gait than race-cma2's, the preset
  for gaits), *race-cma5 behind* (race-cma2's gait is better) or *level* (not shown to
  differ, which is not: shown equal); W2 places it against race-cma4, whose design it
  changes.
"""

from __future__ import annotations

from gaitopt.report import fair, lookahead, successor

GROUP = "successor-wide"
"""The group of race-cma5 on the gait."""
OWN = "wide-race-cma5"
LABEL = "race-cma5"
"""Its configuration and its name in the readings."""
GROUPS = (GROUP,)
"""The groups this module reads (besides confirm-lookahead's runs)."""

HEADING = "race-cma5 on the gait (group successor-wide)"
"""The page's heading of the group's section."""

NOTE = (
    "Asked before its runs (new seeds): race-cma5 (race-cma4 begun with a wider first "
    "step, narrowed where its candidates fall more often than the mean), told 200 trials "
    "from the hand-tuned gait, 20 episodes, against race-cma2 (W1) and race-cma4 (W2) of "
    "the group confirm-lookahead (30 episodes each, the same conditions). Two-sided exact "
    "Mann-Whitney U tests of the episode values (the mean of the R re-evaluations of each "
    f"episode's recommendation), Holm over the two, at {fair.ALPHA}. Level: not shown to "
    "differ, not shown equal."
)

READ = fair.TwoPairRead(
    heading=HEADING,
    group=GROUP,
    own=OWN,
    label=LABEL,
    first=("W1", lookahead.CONFIRM_GROUP, lookahead.CONFIRM_OTHER),
    second=("W2", lookahead.CONFIRM_GROUP, lookahead.CONFIRM_OWN),
    second_other="race-cma4",
    readings={
        f"{LABEL} ahead": "race-cma5 gives a better gait than race-cma2's",
        f"{LABEL} behind": "race-cma2's gait is better than race-cma5's",
        "level": "not shown to differ from race-cma2's gait",
    },
    note=NOTE,
    confirm=None,
    at_trials=successor.AT_200.at_trials,
)
"""race-cma5 against race-cma2 (W1) and race-cma4 (W2) of the group confirm-lookahead;
the verdict is W1's reading, W2 places race-cma5 against race-cma4."""
pairs = READ.pairs
verdict = READ.verdict
section = READ.section
