"""race-cma4 on the gait: does reading the fall model nearer the mean hand over a
better gait?

race-cma4 (:data:`gaitopt.optim.race_cma.PRESETS`) is race-cma3 with its fall model
reading a candidate's fall probability at half its offset from the mean early in the
search, out to the candidate by the race. It was designed on the first four held-out
synthetic suites (docs/optimizers-measured.md). The group ``successor-lookahead``
(src/gaitopt/experiments/configs/successor-lookahead.toml) runs it under the
``confirm-mirrored`` group's conditions (200 trials from the hand-tuned gait, new
seeds), 20 episodes.

The test, fixed with the configuration before its first trial:

- the value of an episode: the mean of the R = 10 re-evaluations of its
  recommendation at 200 trials (``gaitopt reevaluate --group successor-lookahead``);
- two-sided exact Mann-Whitney U tests of race-cma4's 20 episode values against
  race-cma2's 20 (group confirm-mirrored, L1) and race-cma3's 20 (the same group, L2),
  Holm over the two, at :data:`gaitopt.report.stats.ALPHA`;
- the verdict is L1's: *race-cma4 ahead* (a better gait than race-cma2's, the
  successor for gaits), *race-cma4 behind* (race-cma2's gait is better) or *level*
  (not shown to differ, which is not: shown equal); L2 places it against race-cma3,
  whose design it changes.

The group ``confirm-lookahead`` (confirm-lookahead.toml, fixed after that result and
before its own first trial) asks L1 again on episodes of its own, race-cma4 and
race-cma2 side by side, 30 episodes each: one two-sided exact U test (K1), alpha as
above; race-cma4 ahead: its lead over race-cma2 is confirmed.
"""

from __future__ import annotations

from gaitopt.report import fair, mirrored, successor

GROUP = "successor-lookahead"
"""The group of race-cma4 on the gait."""
OWN = "lookahead-race-cma4"
LABEL = "race-cma4"
"""Its configuration and its name in the readings."""
CONFIRM_GROUP = "confirm-lookahead"
CONFIRM_OWN = "confirm-race-cma4-200"
CONFIRM_OTHER = "confirm-lookahead-race-cma2-200"
"""The group that asks L1 again, and its two configurations."""
GROUPS = (GROUP, CONFIRM_GROUP)
"""The groups this module reads (besides confirm-mirrored's runs)."""

HEADING = "race-cma4 on the gait (group successor-lookahead)"
"""The page's heading of the group's section."""

NOTE = (
    "Asked before its runs (new seeds): race-cma4 (race-cma3 with the fall model read "
    "nearer the mean early in the search), told 200 trials from the hand-tuned gait, 20 "
    "episodes, against race-cma2 (L1) and race-cma3 (L2) of the group confirm-mirrored "
    "(20 episodes each, the same conditions). Two-sided exact Mann-Whitney U tests of the "
    "episode values (the mean of the R re-evaluations of each episode's recommendation), "
    f"Holm over the two, at {fair.ALPHA}. Level: not shown to differ, not shown equal."
)


CONFIRM = fair.Reread(
    key="K1",
    group=CONFIRM_GROUP,
    own=CONFIRM_OWN,
    other=CONFIRM_OTHER,
    label=LABEL,
    other_label="race-cma2",
    readings={
        f"{LABEL} ahead": "confirmed: race-cma4 gives a better gait than race-cma2's",
        f"{LABEL} behind": "race-cma2's gait is better than race-cma4's",
        "level": "race-cma4's lead over race-cma2 is not confirmed",
    },
    note=(
        "Asked before its runs (new seeds), after L1's result: race-cma4 and race-cma2 side "
        "by side under the same conditions, 30 episodes each; one two-sided exact "
        f"Mann-Whitney U test of their episode values, at {fair.ALPHA}."
    ),
    at_trials=successor.AT_200.at_trials,
)
"""K1: L1 asked again (group confirm-lookahead)."""

READ = fair.TwoPairRead(
    heading=HEADING,
    group=GROUP,
    own=OWN,
    label=LABEL,
    first=("L1", mirrored.CONFIRM_GROUP, mirrored.CONFIRM_OTHER),
    second=("L2", mirrored.CONFIRM_GROUP, mirrored.CONFIRM_OWN),
    second_other="race-cma3",
    readings={
        f"{LABEL} ahead": "race-cma4 gives a better gait than race-cma2's",
        f"{LABEL} behind": "race-cma2's gait is better than race-cma4's",
        "level": "not shown to differ from race-cma2's gait",
    },
    note=NOTE,
    confirm=CONFIRM,
    at_trials=successor.AT_200.at_trials,
)
"""race-cma4 against race-cma2 (L1) and race-cma3 (L2) of the group confirm-mirrored; the
verdict is L1's reading, L2 places race-cma4 against race-cma3."""
pairs = READ.pairs
verdict = READ.verdict
section = READ.section
confirm_pairs = CONFIRM.pairs
confirm_verdict = CONFIRM.verdict
