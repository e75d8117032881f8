"""race-cma6 on the gait at 1000 trials: do candidates clipped onto the box's walls
hand over a better gait?

race-cma6 (:data:`gaitopt.optim.race_cma.PRESETS`) is race-cma5 with candidates drawn
beyond the box [0, 1]^N clipped onto its walls instead of mirrored back into it. It was
designed on the first four held-out synthetic suites and read blind on a fourteenth
(docs/optimizers-measured.md). At 200 trials from the hand-tuned gait race-cma's presets
seldom reach a wall of P1's box, so the group ``successor-clip``
(src/gaitopt/experiments/configs/successor-clip.toml) runs it at 1000 trials under the
team table's conditions (the ``peers`` and ``successor-1000`` groups', new seeds), 20
episodes.

The test, fixed with the configuration before its first trial:

- the value of an episode: the mean of the R = 10 re-evaluations of its
  recommendation at 1000 trials (``gaitopt reevaluate --group successor-clip``);
- two-sided exact Mann-Whitney U tests of race-cma6's 20 episode values against
  race-cma2's 10 (group successor-1000, C1) and CMA-ES's 10 (group peers, C2), Holm
  over the two, at :data:`gaitopt.report.stats.ALPHA`;
- the verdict is C1's: *race-cma6 ahead* (a better gait at 1000 trials than race-cma2's,
  the preset for gaits), *race-cma6 behind* (race-cma2's gait is better) or *level*
  (not shown to differ, which is not: shown equal); C2 places it against CMA-ES,
  which walks a fifth of its trials next to a wall at this budget.
"""

from __future__ import annotations

from gaitopt.report import fair, successor

GROUP = "successor-clip"
"""The group of race-cma6 on the gait."""
OWN = "clip-race-cma6-1000"
LABEL = "race-cma6"
"""Its configuration and its name in the readings."""
GROUPS = (GROUP,)
"""The groups this module reads (besides the successor-1000 and peers groups' runs)."""

HEADING = "race-cma6 on the gait at 1000 trials (group successor-clip)"
"""The page's heading of the group's section."""

NOTE = (
    "Asked before its runs (new seeds): race-cma6 (race-cma5 with candidates drawn beyond "
    "the box clipped onto its walls), told 1000 trials from the hand-tuned gait under the "
    "team table's conditions, 20 episodes, against race-cma2 (C1, group successor-1000) "
    "and CMA-ES (C2, group peers; 10 episodes each, the same conditions). Two-sided exact "
    "Mann-Whitney U tests of the episode values (the mean of the R re-evaluations of each "
    f"episode's recommendation), Holm over the two, at {fair.ALPHA}. Level: not shown to "
    "differ, not shown equal."
)

READ = fair.TwoPairRead(
    heading=HEADING,
    group=GROUP,
    own=OWN,
    label=LABEL,
    first=("C1", successor.AT_1000.group, successor.AT_1000.own),
    second=("C2", "peers", "cmaes"),
    second_other="CMA-ES",
    readings={
        f"{LABEL} ahead": "race-cma6 gives a better gait at 1000 trials than race-cma2's",
        f"{LABEL} behind": "race-cma2's gait at 1000 trials is better than race-cma6's",
        "level": "not shown to differ from race-cma2's gait at 1000 trials",
    },
    note=NOTE,
    confirm=None,
    at_trials=successor.AT_1000.at_trials,
)
"""race-cma6 against race-cma2 (C1, group successor-1000) and CMA-ES (C2, group
peers); the verdict is C1's reading, C2 places race-cma6 against CMA-ES."""
pairs = READ.pairs
verdict = READ.verdict
section = READ.section
