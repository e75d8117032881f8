"""race-cma's successor on the gait: race-cma2 at 200 and at 1000 trials.

race-cma2 (:data:`gaitopt.optim.race_cma.PRESETS`) was designed on synthetic problems
only. Two groups run it on the gait, each on seeds of its own, and read its episodes
against runs already stored under the same conditions:

- ``successor`` (src/gaitopt/experiments/configs/successor.toml): 200 trials under
  the ``fair`` group's conditions (:mod:`gaitopt.report.fair`), against race-cma (S1)
  and the six paper methods (S2 to S7) of that group;
- ``successor-1000`` (successor-1000.toml): 1000 trials under the team table's
  conditions (the ``peers`` group's), against race-cma (T1) and the nine other
  methods of the team table at 1000 trials (T2 to T10, groups ``peers`` and ``fig2``).

The test of each, fixed with its configuration before its first trial:

- the value of an episode: the mean of the R = 10 re-evaluations of its
  recommendation at the budget (``gaitopt reevaluate --group GROUP``);
- two-sided exact Mann-Whitney U tests of race-cma2's 10 episode values against each
  other run's, Holm over all of them, at :data:`gaitopt.report.stats.ALPHA`;
- per pair: *race-cma2 ahead*, *race-cma2 behind* or *level*, as in the fair group;
- overall: *race-cma2 leads* where it is ahead of every method but race-cma,
  *race-cma2 behind* where any of them is ahead of it, *not shown to lead* otherwise;
  the pair with race-cma says on its own whether it hands over better gaits.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from gaitopt.report import fair
from gaitopt.report.team import TeamEntry

LABEL = "race-cma2"
"""Its name in the readings."""


@dataclass(frozen=True)
class Question:
    """One group's question.

    Attributes:
        group, own: the group and race-cma2's configuration in it.
        at_trials: the budget, and the reading's.
        race_cma: the configuration read as race-cma (the pair said on its own).
        others: (key, group, configuration) of each pair, the page's order; Holm over all.
        against: how the page names the methods of the overall verdict.
    """

    group: str
    own: str
    at_trials: int
    race_cma: str
    others: tuple[tuple[str, str, str], ...]
    against: str


AT_200 = Question(
    group="successor",
    own="successor-race-cma2",
    at_trials=200,
    race_cma=fair.OWN,
    others=(
        ("S1", fair.GROUP, fair.OWN),
        *((f"S{i + 2}", fair.GROUP, name) for i, (_, name) in enumerate(fair.OTHERS)),
    ),
    against="the paper methods (S2 to S7)",
)
"""200 trials, against the fair group."""

AT_1000 = Question(
    group="successor-1000",
    own="successor-race-cma2-1000",
    at_trials=1000,
    race_cma="race-cma",
    others=(
        ("T1", "peers", "race-cma"),
        ("T2", "peers", "cmaes"),
        ("T3", "peers", "optuna-tpe"),
        ("T4", "peers", "nevergrad-tbpsa"),
        ("T5", "fig2", "pgrl"),
        ("T6", "fig2", "pgrl1"),
        ("T7", "fig2", "pgrl2"),
        ("T8", "fig2", "pso1"),
        ("T9", "fig2", "pso2"),
        ("T10", "fig2", "random"),
    ),
    against="the team table's other methods (T2 to T10)",
)
"""1000 trials, against the team table's methods (groups peers and fig2)."""

QUESTIONS = (AT_200, AT_1000)
GROUP = AT_200.group
OWN = AT_200.own
GROUPS = tuple(q.group for q in QUESTIONS)
"""The groups this module reads."""

HEADING = "race-cma2 on the gait (groups successor and successor-1000)"
"""The page's heading of the groups' section."""

NOTE = (
    "Asked before their runs (new seeds): race-cma2 told 200 trials and started from the "
    "hand-tuned gait, as every method of the fair group (group successor), and told 1000 "
    "trials under the team table's conditions (group successor-1000). Two-sided exact "
    "Mann-Whitney U tests of its episode values (the mean of the R re-evaluations of each "
    "episode's recommendation) against each other run's, Holm over each table, at "
    f"{fair.ALPHA}; race-cma2 leads where it is ahead of every method but race-cma. Level "
    "means no difference found, not equivalence."
)


def pairs(
    entries: Sequence[TeamEntry],
    episodes: Mapping[str, tuple[int, int]],
    question: Question = AT_200,
) -> list[fair.Pair]:
    """The question's pairs, tested and read; ``episodes`` as in
    :func:`gaitopt.report.fair.pairs` (every group's runs)."""
    return fair.compare(
        (question.group, question.own),
        question.others,
        entries,
        episodes,
        label=LABEL,
        at_trials=question.at_trials,
    )


def overall(rows: Sequence[fair.Pair], question: Question = AT_200) -> str:
    """Against every method but race-cma: ``race-cma2 leads``, ``race-cma2 behind``,
    ``not shown to lead`` or ``no verdict yet``."""
    return fair.overall([r for r in rows if r.other != question.race_cma], LABEL)


def _part(
    entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]], q: Question
) -> str:
    rows = pairs(entries, episodes, q)
    [against_race_cma] = [r for r in rows if r.other == q.race_cma]
    verdicts = (
        f"Against race-cma ({against_race_cma.key}): **{against_race_cma.reading}**. "
        f"Against {q.against}: **{overall(rows, q)}**."
    )
    family = {7: "seven", 10: "ten"}.get(len(q.others), str(len(q.others)))
    body = fair.table(rows, label=LABEL, other="the other", family=family, verdict=False)
    return f"### At {q.at_trials} trials (group {q.group})\n\n{body}\n\n{verdicts}"


def section(entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]) -> str:
    """The page's section: heading, each question whose group has a run (its pairs and
    verdicts), :data:`NOTE`."""
    parts = [_part(entries, episodes, q) for q in QUESTIONS if q.own in episodes]
    return "\n\n".join([f"## {HEADING}", *parts, NOTE])
