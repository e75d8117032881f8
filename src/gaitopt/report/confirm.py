"""race-cma's lead, tested on episodes of its own (the ``confirm`` group).

The team's table (:mod:`gaitopt.report.team`) reads every method's re-evaluated
recommendation off the same 10 episodes that chose its leader, and there gaitopt's
race-cma leads at 200 and at 1000 trials without being separated from the best paper
method (PSO 1 at 200, P(A > B) = 0.69; PGRL at 1000, 0.73). Data that picked a pair
cannot also confirm it, so the ``confirm`` group (``gaitopt experiment confirm``)
runs the two pairs again under new configuration names, hence with new seeds, and
with as many episodes as the U test needs for a power of 0.8 at those effect sizes
(Noether's formula: 25 per method at 1000 trials, 36 at 200).

Each pair is a question of its own, fixed before its runs (a team has 200 robot
trials or 1000, not both): one two-sided Mann-Whitney U test on the episode values
(the mean of the R re-evaluations of each episode's recommendation,
:func:`gaitopt.report.team.episode_values`), at :data:`gaitopt.report.stats.ALPHA`
without an adjustment across the two. *Confirmed* where it finds race-cma ahead,
*contradicted* where it finds the other method ahead, *not confirmed* otherwise; no
verdict until both runs have finished all their episodes and their recommendations
are re-evaluated (``gaitopt reevaluate --group confirm``).

Nothing here reads a database: ``gaitopt findings`` (cli) builds the
:class:`~gaitopt.report.team.TeamEntry` values from the store.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from gaitopt.report import stats
from gaitopt.report import team as teams
from gaitopt.report.stats import ALPHA, format_p
from gaitopt.report.team import TeamEntry

GROUP = "confirm"
"""The group of the runs (src/gaitopt/experiments/configs/confirm.toml)."""

KIND = "recommended"
"""The gait each episode is judged by: the optimiser's recommendation at its budget."""


@dataclass(frozen=True)
class Question:
    """One pair of the ``confirm`` group, asked before its runs.

    Attributes:
        key: short name on the page (``D1``).
        statement: the claim, in words.
        at_trials: the budget both runs were told, and the reading's.
        own: gaitopt's configuration (race-cma).
        other: the paper method's configuration.
        planned_episodes: the episodes the power calculation asked for.
    """

    key: str
    statement: str
    at_trials: int
    own: str
    other: str
    planned_episodes: int


QUESTIONS: tuple[Question, ...] = (
    Question(
        "D1",
        "with 1000 trials, race-cma's recommendation walks better again than PGRL's",
        1000,
        "confirm-race-cma",
        "confirm-pgrl",
        25,
    ),
    Question(
        "D2",
        "with 200 trials, race-cma's recommendation walks better again than PSO 1's",
        200,
        "confirm-race-cma-200",
        "confirm-pso1-200",
        36,
    ),
)
"""The two questions, in the order of the team's table (docs/reproduction.md)."""


@dataclass(frozen=True)
class Answer:
    """A question with its numbers, test and verdict.

    Attributes:
        own, other: the two runs' episode values (None: not re-evaluated yet).
        test: the U test of ``own`` against ``other`` (None without both).
        verdict: ``confirmed``, ``not confirmed``, ``contradicted`` or
            ``no verdict yet``.
        note: why there is no verdict yet, or what qualifies it.
    """

    question: Question
    own: TeamEntry | None
    other: TeamEntry | None
    test: stats.UTest | None
    verdict: str
    note: str


def answer(
    question: Question,
    entries: Sequence[TeamEntry],
    episodes: Mapping[str, tuple[int, int]],
) -> Answer:
    """The answer to ``question`` from the re-evaluated ``entries``.

    ``episodes``: per configuration name, (episodes finished, episodes planned) of its
    run; a configuration without a run is missing from it.
    """
    found = {
        e.run: e
        for e in entries
        if e.kind == KIND and e.at_trials == question.at_trials and e.group == GROUP
    }
    own, other = found.get(question.own), found.get(question.other)
    waiting = []
    for name, entry in ((question.own, own), (question.other, other)):
        done, planned = episodes.get(name, (0, 0))
        if name not in episodes:
            waiting.append(f"{name}: no run (gaitopt experiment {GROUP})")
        elif done < planned:
            waiting.append(f"{name}: {done}/{planned} episodes")
        elif entry is None or len(entry.values) < done:
            got = 0 if entry is None else len(entry.values)
            waiting.append(
                f"{name}: {got}/{done} recommendations re-evaluated "
                f"(gaitopt reevaluate --group {GROUP})"
            )
    test = None
    if own is not None and other is not None and min(len(own.values), len(other.values)) >= 2:
        test = stats.mann_whitney_u(
            own.values, other.values, name_a=question.own, name_b=question.other, exact=True
        )
    if waiting or test is None:
        return Answer(question, own, other, test, "no verdict yet", "; ".join(waiting))
    if test.p_value >= ALPHA:
        return Answer(question, own, other, test, "not confirmed", "no difference found")
    if test.median_a > test.median_b or (test.median_a == test.median_b and test.p_a_beats_b > 0.5):
        return Answer(question, own, other, test, "confirmed", "")
    return Answer(question, own, other, test, "contradicted", "the paper method ahead")


def answers(entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]) -> list[Answer]:
    """Every question of :data:`QUESTIONS` answered (see :func:`answer`)."""
    return [answer(q, entries, episodes) for q in QUESTIONS]


def side(entry: TeamEntry | None) -> str:
    """One side of a comparison: the median of its episode values [quartiles], its
    episodes and its falls among its re-evaluations; a dash without values."""
    if entry is None or not entry.values:
        return "–"
    q1, q3 = np.percentile(entry.values, [25, 75])
    return (
        f"{entry.median:.3f} [{q1:.3f}, {q3:.3f}], {len(entry.values)} ep., "
        f"falls {entry.falls} of {entry.reevals}"
    )


def table(rows: Sequence[Answer]) -> str:
    """The answers as markdown: a row per question."""
    lines = [
        "| | question | race-cma: median of episode values [quartiles] | paper method: the same "
        "| P(A > B), p | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        q = r.question
        test = "–" if r.test is None else f"{r.test.p_a_beats_b:.2f}, {format_p(r.test.p_value)}"
        word = f"**{r.verdict}**" + (f" ({r.note})" if r.note else "")
        lines.append(
            f"| {q.key} | {q.statement} ({q.planned_episodes} episodes each: {q.own} "
            f"against {q.other}) | "
            f"{side(r.own)} | {side(r.other)} | {test} | {word} |"
        )
    return "\n".join(lines)


NOTE = (
    "Each row is a question of its own, asked before its runs (group confirm, new "
    "seeds): a two-sided Mann-Whitney U test on the episode values (the mean of the R "
    "re-evaluations of each episode's recommendation; exact p up to "
    f"{stats.EXACT_MAX_PAIRS} pairs of episodes, the normal approximation beyond), at "
    f"{ALPHA} without an adjustment across the two."
)


def readings_table(entries: Sequence[TeamEntry], group: str = GROUP) -> str:
    """Every run of the group read every way (its recommendation; its K best by the
    median and by the mean of their K*R walks), with the falls beside each (markdown):
    only the recommendation is the questions' reading, the others are shown beside it.
    Empty without entries of ``group``."""
    mine = [e for e in entries if e.group == group and e.values]
    if not mine:
        return ""
    lines = [
        "| budget | run | gait chosen by | episodes | median of episode values [quartiles] "
        "| mean of episode values | falls in the re-evaluations |",
        "|---|---|---|---|---|---|---|",
    ]
    order = {
        kind: i
        for i, kind in enumerate(
            (teams.RECOMMENDED, teams.OWN, teams.COMMON, teams.TOP_K, teams.TOP_K_MEAN)
        )
    }
    for e in sorted(mine, key=lambda e: (e.at_trials, e.run, order.get(e.kind, 9))):
        q1, q3 = np.percentile(e.values, [25, 75])
        lines.append(
            f"| {e.at_trials} | {e.run} | {teams.chosen_by(e.kind)} | {len(e.values)} | "
            f"{e.median:.3f} [{q1:.3f}, {q3:.3f}] | {np.mean(e.values):.3f} | "
            f"{e.falls} of {e.reevals} |"
        )
    return "\n".join(lines)


def section(entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]) -> str:
    """The page's section body: the answers (:func:`table`), :data:`NOTE`, and every
    run's readings (:func:`readings_table`) where it has any."""
    parts = [table(answers(entries, episodes)), NOTE, readings_table(entries)]
    return "\n\n".join(p for p in parts if p)
