"""race-cma7 on the gait at 200 trials: does a shorter race at a short budget hand over
a better gait?

race-cma7 (:data:`gaitopt.optim.race_cma.PRESETS`) is race-cma6 whose final race takes
20 % of the budget from 800 trials on and in proportion less below (5 % of 200 trials,
``race_full_budget``), so that at 200 trials its search runs 30 trials longer. It was
designed on the first four held-out synthetic suites and fixed before a sixteenth was
read (docs/optimizers-measured.md). The group ``successor-short-race``
(src/gaitopt/experiments/configs/successor-short-race.toml) runs it under the
``confirm-lookahead`` group's conditions (200 trials from the hand-tuned gait, new
seeds), 20 episodes.

The test, fixed with the configuration before its first trial:

- the value of an episode: the mean of the R = 10 re-evaluations of its
  recommendation at 200 trials (``gaitopt reevaluate --group successor-short-race``);
- two-sided exact Mann-Whitney U tests of race-cma7's 20 episode values against
  race-cma2's 30 (group confirm-lookahead, R1) and race-cma5's 20 (group
  successor-wide, R2), Holm over the two, at :data:`gaitopt.report.stats.ALPHA`;
- the verdict is R1's: *race-cma7 ahead* (a better gait than race-cma2's, the preset
  for gaits), *race-cma7 behind* (race-cma2's gait is better) or *level* (not shown to
  differ, which is not: shown equal); R2 places it against race-cma5, whose race it
  shortens (race-cma6, between the two, was not run on the gait at 200 trials; it
  differs from race-cma5 only at the box's walls).
"""

from __future__ import annotations

from gaitopt.report import fair, lookahead, successor, wide

GROUP = "successor-short-race"
"""The group of race-cma7 on the gait."""
OWN = "short-race-cma7"
LABEL = "race-cma7"
"""Its configuration and its name in the readings."""
GROUPS = (GROUP,)
"""The groups this module reads (besides confirm-lookahead's and successor-wide's runs)."""

HEADING = "race-cma7 on the gait (group successor-short-race)"
"""The page's heading of the group's section."""

NOTE = (
    "Asked before its runs (new seeds): race-cma7 (race-cma6 with a race of 5 % instead "
    "of 20 % of 200 trials), told 200 trials from the hand-tuned gait, 20 episodes, "
    "against race-cma2 (R1, group confirm-lookahead, 30 episodes) and race-cma5 (R2, "
    "group successor-wide, 20 episodes), all under the same conditions. Two-sided exact "
    "Mann-Whitney U tests of the episode values (the mean of the R re-evaluations of each "
    f"episode's recommendation), Holm over the two, at {fair.ALPHA}. Level: not shown to "
    "differ, not shown equal."
)

READ = fair.TwoPairRead(
    heading=HEADING,
    group=GROUP,
    own=OWN,
    label=LABEL,
    first=("R1", lookahead.CONFIRM_GROUP, lookahead.CONFIRM_OTHER),
    second=("R2", wide.GROUP, wide.OWN),
    second_other="race-cma5",
    readings={
        f"{LABEL} ahead": "race-cma7 gives a better gait than race-cma2's",
        f"{LABEL} behind": "race-cma2's gait is better than race-cma7's",
        "level": "not shown to differ from race-cma2's gait",
    },
    note=NOTE,
    confirm=None,
    at_trials=successor.AT_200.at_trials,
)
"""race-cma7 against race-cma2 (R1, group confirm-lookahead) and race-cma5 (R2, group
successor-wide); the verdict is R1's reading, R2 places race-cma7 against race-cma5."""
pairs = READ.pairs
verdict = READ.verdict
section = READ.section
