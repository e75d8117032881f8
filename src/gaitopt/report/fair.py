"""Equal footing at 200 trials: race-cma against every paper method started as it is.

The ``confirm`` group's D2 (:mod:`gaitopt.report.confirm`) compared race-cma, which
starts from the hand-tuned gait, with PSO 1, which starts at random as in the paper:
the start, not the method, may have made its difference. The ``fair`` group
(src/gaitopt/experiments/configs/fair.toml) starts every method from the hand-tuned
gait (PSO's first swarm and random search's samples around it,
``start_spread = 0.05``, race-cma's own first step size) with a budget of 200 trials,
10 episodes each, on seeds of its own.

The test, fixed with the configuration before its first trial:

- the value of an episode: the mean of the R = 10 re-evaluations of its
  recommendation after 200 trials (``gaitopt reevaluate --group fair``;
  :func:`gaitopt.report.team.episode_values`, ``recommended``);
- per paper method: the two-sided exact Mann-Whitney U test of race-cma's episode
  values against the method's, Holm over the six, at
  :data:`gaitopt.report.stats.ALPHA`;
- per pair: *race-cma ahead* where the adjusted p is below alpha and P(race-cma >
  method) > 1/2, *race-cma behind* where it is below alpha the other way, *level*
  otherwise (no difference found: not equivalence);
- overall: *race-cma leads* where it is ahead of all six, *race-cma behind* where any
  method is ahead of it, *not shown to lead* otherwise; *no verdict yet* until every
  run has finished its episodes and every recommendation is re-evaluated.

The K best (by the median and by the mean of their re-evaluations, with their falls)
are shown beside it by :func:`gaitopt.report.confirm.readings_table`'s rule, with no
verdict: the question is asked of the gait a team gets.

Nothing here reads a database: ``gaitopt findings`` (cli) builds the
:class:`~gaitopt.report.team.TeamEntry` values from the store.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from gaitopt.report import confirm, stats
from gaitopt.report.stats import ALPHA, format_p
from gaitopt.report.team import COMMON, RECOMMENDED, TeamEntry, chosen_by
from gaitopt.report.team import OWN as OWN_RULE

GROUP = "fair"
"""The group of the runs (src/gaitopt/experiments/configs/fair.toml)."""

AT_TRIALS = 200
"""The budget every run is told, and the reading's."""

OWN = "fair-race-cma"
"""race-cma's configuration in the group."""

OTHERS: tuple[tuple[str, str], ...] = (
    ("F1", "fair-pgrl"),
    ("F2", "fair-pgrl1"),
    ("F3", "fair-pgrl2"),
    ("F4", "fair-pso1"),
    ("F5", "fair-pso2"),
    ("F6", "fair-random"),
)
"""(key, configuration) of each paper method, in the page's order; Holm runs over all."""

EPISODES = 10
"""Episodes per configuration, planned."""


@dataclass(frozen=True)
class Pair:
    """race-cma against one paper method.

    Attributes:
        key: ``F1`` .. ``F6``.
        other: the paper method's configuration.
        own, theirs: the two entries (None: not re-evaluated yet).
        test: the U test of race-cma against it, Holm-adjusted over the six (None
            until both have two values).
        reading: ``race-cma ahead``, ``race-cma behind``, ``level`` or
            ``no verdict yet``.
        note: why there is no verdict yet.
        own_name: the own configuration.
    """

    key: str
    other: str
    own: TeamEntry | None
    theirs: TeamEntry | None
    test: stats.UTest | None
    reading: str
    note: str
    own_name: str = OWN


def _waiting(
    name: str,
    entry: TeamEntry | None,
    episodes: Mapping[str, tuple[int, int]],
    kind: str = RECOMMENDED,
    group: str = GROUP,
) -> str:
    if name not in episodes:
        return f"{name}: no run (gaitopt experiment {group})"
    done, planned = episodes[name]
    if done < planned:
        return f"{name}: {done}/{planned} episodes"
    got = 0 if entry is None else len(entry.values)
    if got < done:
        what = "recommendations" if kind == RECOMMENDED else f"gaits by {chosen_by(kind)}"
        flag = "" if kind == RECOMMENDED else f" --kind {kind}"
        return (
            f"{name}: {got}/{done} {what} re-evaluated (gaitopt reevaluate --group {group}{flag})"
        )
    return ""


def compare(
    own: tuple[str, str],
    others: Sequence[tuple[str, str, str]],
    entries: Sequence[TeamEntry],
    episodes: Mapping[str, tuple[int, int]],
    *,
    kind: str = RECOMMENDED,
    label: str = "race-cma",
    at_trials: int = AT_TRIALS,
) -> list[Pair]:
    """One configuration against others, each pair tested and read by the module's rule
    (two-sided exact U tests, Holm over all of ``others``, tested or not).

    ``own``: (group, configuration); ``others``: (key, group, configuration) each;
    ``episodes``: per configuration, (episodes finished, planned) of its run; ``label``:
    the own method's name in the readings (``label ahead``, ``label behind``);
    ``at_trials``: the budget the episode values are read at.
    """

    def entry(group: str, name: str) -> TeamEntry | None:
        for e in entries:
            if (e.group, e.run, e.kind, e.at_trials) == (group, name, kind, at_trials):
                return e
        return None

    own_group, own_name = own
    mine = entry(own_group, own_name)
    raw: dict[str, stats.UTest] = {}
    for _, group, name in others:
        theirs = entry(group, name)
        if (
            mine is not None
            and theirs is not None
            and min(len(mine.values), len(theirs.values)) >= 2
        ):
            raw[name] = stats.mann_whitney_u(
                mine.values, theirs.values, name_a=own_name, name_b=name, exact=True
            )
    # the family is all of them, tested or not: one still waiting counts with p = 1
    adjusted = stats.holm([raw[n].p_value if n in raw else 1.0 for _, _, n in others])
    out = []
    for (key, group, name), p in zip(others, adjusted, strict=True):
        theirs = entry(group, name)
        test = stats.with_holm(raw[name], p) if name in raw else None
        notes = [
            w
            for w in (
                _waiting(own_name, mine, episodes, kind, own_group),
                _waiting(name, theirs, episodes, kind, group),
            )
            if w
        ]
        if notes or test is None:
            note = "; ".join(notes)
            out.append(Pair(key, name, mine, theirs, test, "no verdict yet", note, own_name))
            continue
        if test.p_holm >= ALPHA:
            reading = "level"
        else:
            reading = f"{label} ahead" if test.p_a_beats_b > 0.5 else f"{label} behind"
        out.append(Pair(key, name, mine, theirs, test, reading, "", own_name))
    return out


def pairs(
    entries: Sequence[TeamEntry],
    episodes: Mapping[str, tuple[int, int]],
    kind: str = RECOMMENDED,
) -> list[Pair]:
    """Every pair of :data:`OTHERS`, tested and read (see the module's rule).

    ``episodes``: per configuration, (episodes finished, episodes planned) of its run;
    one without a run is missing from it. ``kind``: how each episode's gait is chosen
    (the pre-registered test's is ``recommended``; ``own`` and ``common`` read the same
    episodes by each method's own output and by one rule for all, the same test).
    """
    others = [(key, GROUP, name) for key, name in OTHERS]
    return compare((GROUP, OWN), others, entries, episodes, kind=kind)


def relation(reading: str, label: str) -> str:
    """A pair's reading as the relation of ``label`` to the other: ``level with``,
    ``ahead of`` or ``behind`` (for ``level``, ``LABEL ahead``, ``LABEL behind``)."""
    return {"level": "level with", f"{label} ahead": "ahead of", f"{label} behind": "behind"}[
        reading
    ]


NOT_ALL_IN = "no verdict yet (a run is not all in)"
"""A verdict in words while a run of its pairs is not all in."""


def readings_by_key(rows: Sequence[Pair]) -> dict[str, str] | None:
    """Each pair's reading by its key; None while any pair has no verdict yet."""
    if any(r.reading == "no verdict yet" for r in rows):
        return None
    return {r.key: r.reading for r in rows}


def overall(rows: Sequence[Pair], label: str = "race-cma") -> str:
    """The verdict from the pairs: ``LABEL leads`` (ahead of all), ``LABEL behind``
    (behind any), ``not shown to lead`` or ``no verdict yet``."""
    readings = [r.reading for r in rows]
    if not readings or "no verdict yet" in readings:
        return "no verdict yet"
    if f"{label} behind" in readings:
        return f"{label} behind"
    if all(r == f"{label} ahead" for r in readings):
        return f"{label} leads"
    return "not shown to lead"


def _side(name: str, entry: TeamEntry | None) -> str:
    return f"{name}: {confirm.side(entry)}"


def table(
    rows: Sequence[Pair],
    label: str = "race-cma",
    other: str = "paper method",
    family: str = "six",
    verdict: bool = True,
) -> str:
    """The pairs as markdown, then (``verdict``) the overall verdict. ``family`` names
    how many tests Holm adjusts over ("one": a single test, nothing to adjust)."""
    adjusted = "p (one test: not adjusted)" if family == "one" else f"p (Holm over {family})"
    lines = [
        f"| | {label}: median of episode values [quartiles] | {other}: the same "
        f"| P({label} > it), p, {adjusted} | reading |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        t = r.test
        test = (
            "–"
            if t is None
            else f"{t.p_a_beats_b:.2f}, {format_p(t.p_value)}, {format_p(t.p_holm)}"
        )
        word = f"**{r.reading}**" + (f" ({r.note})" if r.note else "")
        lines.append(
            f"| {r.key} | {_side(r.own_name, r.own)} | {_side(r.other, r.theirs)} | {test} "
            f"| {word} |"
        )
    if verdict:
        lines.append(f"\nOverall: **{overall(rows)}**.")
    return "\n".join(lines)


NOTE = (
    f"Asked before its runs (group {GROUP}, new seeds): every method told {AT_TRIALS} trials "
    "and started from the hand-tuned gait (PSO's first swarm and random search's samples "
    "around it, start_spread 0.05). Per paper method, a two-sided exact Mann-Whitney U "
    "test on the episode values (the mean of the R re-evaluations of each episode's "
    f"recommendation), Holm over the six, at {ALPHA}; race-cma leads where it is ahead "
    "of all six. Level means no difference found, not equivalence."
)


HEADING = "Equal footing at 200 trials (group fair)"
"""The page's heading of the group's section."""


OTHER_RULES_NOTE = (
    "The same episodes and the same test (Holm over six per table), each episode's gait "
    "chosen another way: by each method's own output (PGRL its policy, PSO its swarm's "
    "best; race-cma's and random search's own output is their recommendation) and by the "
    "common rule (for every method alike, the vector of highest shrunken mean among its "
    "200 trials). Not part of the pre-registered test: shown so that the answer does not "
    "rest on one way of picking the gait."
)


@dataclass(frozen=True)
class Reread:
    """A first read asked again on episodes of its own, fixed before their first trial:
    ``own`` and ``other``, two configurations of ``group`` run side by side, one
    two-sided exact U test (``key``) of their episode values at ``at_trials``.

    ``readings`` says each reading (``"<label> ahead"``, ``"<label> behind"``,
    ``"level"``) in words; ``note`` is the page's sentence on how it was asked.
    """

    key: str
    group: str
    own: str
    other: str
    label: str
    other_label: str
    readings: Mapping[str, str]
    note: str
    at_trials: int

    def pairs(
        self, entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]
    ) -> list[Pair]:
        """The one pair, tested and read (as :func:`compare`)."""
        return compare(
            (self.group, self.own),
            [(self.key, self.group, self.other)],
            entries,
            episodes,
            label=self.label,
            at_trials=self.at_trials,
        )

    def verdict(self, rows: Sequence[Pair]) -> str:
        """The reading of the one pair in words."""
        [row] = rows
        if row.reading == "no verdict yet":
            return NOT_ALL_IN
        return self.readings[row.reading]

    def part(
        self, entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]
    ) -> list[str]:
        """The page's subsection (heading, table, verdict, note), once a run is stored;
        nothing before."""
        if self.own not in episodes and self.other not in episodes:
            return []
        rows = self.pairs(entries, episodes)
        return [
            f"### On episodes of their own (group {self.group})",
            table(rows, label=self.label, other=self.other_label, family="one", verdict=False),
            f"**{self.verdict(rows)}**.",
            self.note,
        ]


@dataclass(frozen=True)
class TwoPairRead:
    """A group on the gait read by two pairs, then asked again: configuration ``own`` of
    ``group`` against ``first`` and ``second`` (each ``(key, group, configuration)``),
    two-sided exact U tests, Holm over the two, at ``at_trials``; the verdict is the
    first pair's (``readings``, as :class:`Reread`'s), and the second places ``label``
    against ``second_other``. ``confirm`` asks the first again on episodes of its own
    (None: not asked again).
    """

    heading: str
    group: str
    own: str
    label: str
    first: tuple[str, str, str]
    second: tuple[str, str, str]
    second_other: str
    readings: Mapping[str, str]
    note: str
    confirm: Reread | None
    at_trials: int

    def pairs(
        self, entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]
    ) -> list[Pair]:
        """The two pairs, tested and read; ``episodes`` as in :func:`pairs` (every
        group's runs)."""
        return compare(
            (self.group, self.own),
            [self.first, self.second],
            entries,
            episodes,
            label=self.label,
            at_trials=self.at_trials,
        )

    def verdict(self, rows: Sequence[Pair]) -> str:
        """In words: the first pair's reading (by ``readings``), then where the second
        puts ``label`` against ``second_other`` (:func:`relation`); :data:`NOT_ALL_IN`
        while a run is not all in."""
        by_key = readings_by_key(rows)
        if by_key is None:
            return NOT_ALL_IN
        second = relation(by_key[self.second[0]], self.label)
        return f"{self.readings[by_key[self.first[0]]]}; {second} {self.second_other}"

    def section(self, entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]) -> str:
        """The page's section: heading, the two pairs, the verdict, the note; then, once
        the confirming group has a run, its pair and verdict."""
        parts = [f"## {self.heading}"]
        if self.own in episodes:
            rows = self.pairs(entries, episodes)
            body = table(rows, label=self.label, other="the other", family="two", verdict=False)
            parts += [body, f"**{self.verdict(rows)}**.", self.note]
        if self.confirm is not None:
            parts += self.confirm.part(entries, episodes)
        return "\n\n".join(parts)


def section(entries: Sequence[TeamEntry], episodes: Mapping[str, tuple[int, int]]) -> str:
    """The page's section: heading, :func:`table`, :data:`NOTE`, the same test under
    each method's own output and under the common rule (where re-evaluated), and every
    run's readings (its recommendation, own and common output, its K best by the
    median and by the mean, falls)."""
    from gaitopt.report import confirm

    mine = [e for e in entries if e.group == GROUP]
    readings = confirm.readings_table(mine, group=GROUP)
    parts = [f"## {HEADING}", table(pairs(entries, episodes)), NOTE]
    others = [
        (kind, table(pairs(entries, episodes, kind)))
        for kind in (OWN_RULE, COMMON)
        if any(e.kind == kind for e in mine)
    ]
    if others:
        parts.append(OTHER_RULES_NOTE)
        parts += [f"Gait chosen by {chosen_by(kind)}:\n\n{t}" for kind, t in others]
    parts.append(readings)
    return "\n\n".join(p for p in parts if p)
