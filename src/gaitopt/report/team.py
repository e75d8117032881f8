"""Which method a team should use: each method's chosen gaits, re-evaluated.

The paper's protocol re-evaluates each episode's K best individuals (by their mean
over the search), which for methods that sample each vector once are its luckiest
trials; a team on a robot deploys one gait. So the team's table reads both off the
same runs of the groups that share the P1 problem, start and seeds (fig2 and peers),
at the runs' own budget and at 200 trials (``gaitopt reevaluate --at 200 1000``):

- ``recommended``: the optimiser's recommendation, re-evaluated R times; one value per
  episode, the mean of its R;
- ``top-k``: the protocol's K best, one value per episode, the median of its K*R;
- ``top-k-mean``: the same K*R re-evaluations, one value per episode, their mean;
- ``own``: each method's own output as its algorithm defines it (PGRL its current
  policy, PSO its global best; for the others their recommendation), the mean of its
  R re-evaluations;
- ``common``: one rule for every method, the vector of highest shrunken mean among its
  search trials (``protocol.shrunken_best``), the mean of its R re-evaluations.

``recommended`` mixes rules (race-cma's raced incumbent against the best 3-trial mean
of PGRL's, PSO's and random search's archives, a pick that favours lucky vectors);
``own`` and ``common`` are the two fair readings: each method as it is meant to be
used, and every method chosen from alike (:data:`RULES_NOTE`, :func:`rules_table`).

Both readings of the K best stand beside their falls, because they answer different
questions: the median of an episode's K*R walks does not move while fewer than half
of them fall, the mean counts every fall (:data:`READING_NOTE`).

At each budget and way of choosing, the leader (highest median episode value) is
tested against every other method (exact U on the episode values, Holm over those
comparisons), and gaitopt's own method against the best peer and the best paper
method. docs/reproduction.md ("The team's question") explains the choice.

Nothing here reads a database: ``gaitopt findings`` (cli) builds the
:class:`TeamEntry` values from the store.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from gaitopt.report import stats
from gaitopt.report.stats import ALPHA, format_p

if TYPE_CHECKING:
    from gaitopt.experiments.reevaluate import Reevaluated

TEAM_GROUPS = ("fig2", "peers")
"""The groups whose methods run the same problem, start, protocol and seed (P1)."""

TEAM_AT_TRIALS = (200,)
"""The earlier budget the team's table reads off the same runs (besides each run's own)."""

OWN_METHOD = "race-cma"
"""gaitopt's own method (docs/optimizers.md): its registry name, and the name of its
configuration in the ``peers`` group."""


def is_own(entry: TeamEntry, own: str = OWN_METHOD) -> bool:
    """Whether ``entry`` is a run of gaitopt's own method (by configuration or method)."""
    return entry.run == own or entry.method == own


PAPER_GROUP, PEERS_GROUP = TEAM_GROUPS

RECOMMENDED, TOP_K, TOP_K_MEAN = "recommended", "top-k", "top-k-mean"
"""The team's ways of reading a run: its recommendation (the mean of its R walks), the
protocol's K best by the median of their K*R walks, and the same by their mean."""

OWN, COMMON = "own", "common"
"""The two fair ways: each method's own output, and the common rule (the mean of R)."""

ONE_VECTOR = (RECOMMENDED, OWN, COMMON)
"""The readings of one vector per episode (its value: the mean of its R walks)."""

READINGS: dict[str, tuple[str, ...]] = {
    RECOMMENDED: (RECOMMENDED,),
    TOP_K: (TOP_K, TOP_K_MEAN),
    OWN: (OWN,),
    COMMON: (COMMON,),
}
"""For each kind of stored re-evaluation (``gaitopt reevaluate``), the readings of it."""

RULES_NOTE = (
    "Two fair ways of choosing each method's gait, beside its recommendation (whose rule "
    "differs: race-cma's raced incumbent, the best 3-trial mean of every vector PGRL, PSO "
    "and random search tried, a pick that favours lucky vectors). *Its own rule*: what "
    "the method's algorithm hands over, PGRL its current policy, PSO its global best, "
    "random search, race-cma and the peers their recommendation (the same gait, so the "
    "same values). *The common rule*: for every method alike, among the vectors of its "
    "search trials the one of highest shrunken mean, each vector's mean pulled towards "
    "the episode's mean of means by as much as its count of trials and the episode's "
    "noise say it may be luck (the normal-normal model's estimate; noise pooled within "
    "vectors, spread between them by moments; for a method that walks each vector once, "
    "as TBPSA, its single best trial). It spends no trial: it reads only the "
    "search's own, so every method keeps its budget. Each is re-evaluated R times, the "
    "episode's value the mean of them."
)
"""What the own and the common rule are (the findings page's note)."""

READING_NOTE = (
    "The K best are read two ways, each beside the falls among their re-evaluations: "
    "by the median of each episode's K*R walks (the paper's box plots) and by their mean. "
    "The mean answers a team's question, what the gait it gets will do when it walks it "
    "again: every walk counts, a fall with the little fitness it leaves, while the "
    "median does not move as long as fewer than half of the walks fall."
)
"""Which reading of the K best answers a team's question, and why."""


def chosen_by(kind: str) -> str:
    """How the table names a reading: ``its recommendation``, ``its own rule``, ``the
    common rule``, ``the protocol's K best (median)`` or ``(mean)``."""
    if kind == RECOMMENDED:
        return "its recommendation"
    if kind == OWN:
        return "its own rule"
    if kind == COMMON:
        return "the common rule"
    return f"the protocol's K best ({'mean' if kind == TOP_K_MEAN else 'median'})"


@dataclass(frozen=True)
class TeamEntry:
    """One method's episode values at one budget, for one way of choosing its gait.

    ``values``: one per episode: the mean of the R re-evaluations of its recommendation
    (``recommended``), or the median of the K*R re-evaluations of its K best
    (``top-k``, the paper's rule).
    """

    run: str
    kind: str
    at_trials: int
    values: tuple[float, ...]
    group: str = ""
    """The group it was run in (``fig2``: a paper method, ``peers``: a peer or ours)."""
    falls: int = 0
    """Re-evaluations (of all its episodes) in which the robot fell, of ``reevals``."""
    reevals: int = 0
    optimism: float | None = None
    """How far the chooser's own estimate lies above what its gait does again
    (:func:`estimate_optimism`); None where it gave none."""
    method: str = ""
    """The optimiser's registry name (a configuration of :data:`OWN_METHOD` with another
    budget is gaitopt's own method too)."""

    @property
    def median(self) -> float:
        return float(np.median(self.values))


def episode_values(kind: str, reevaluated: Sequence[Reevaluated]) -> tuple[float, ...]:
    """One value per episode from ``gaitopt.experiments.reevaluate.reevaluated``'s rows.

    ``recommended``, ``own``, ``common``: the mean of the episode's R re-evaluations of
    its one vector; ``top-k``: the median of its K*R (as
    :func:`gaitopt.report.data.episode_medians`); ``top-k-mean``: the mean of its K*R.
    """
    if kind not in (*ONE_VECTOR, TOP_K, TOP_K_MEAN):
        raise ValueError(f"unknown reading {kind!r}")
    by_episode: dict[int, list[float]] = {}
    for r in reevaluated:
        by_episode.setdefault(r.episode, []).append(r.fitness)
    pick = np.median if kind == TOP_K else np.mean
    return tuple(float(pick(v)) for _, v in sorted(by_episode.items()))


def entries_of(
    stored: str,
    reevaluated: Sequence[Reevaluated],
    *,
    run: str,
    at_trials: int,
    group: str,
    method: str,
) -> list[TeamEntry]:
    """A :class:`TeamEntry` per reading (:data:`READINGS`) of the re-evaluations of
    kind ``stored`` of ``run`` after ``at_trials`` trials; empty without rows."""
    if not reevaluated:
        return []
    falls = sum(r.fell for r in reevaluated)
    optimism = estimate_optimism(reevaluated)
    return [
        TeamEntry(
            run,
            kind,
            at_trials,
            episode_values(kind, reevaluated),
            group=group,
            falls=falls,
            reevals=len(reevaluated),
            optimism=optimism,
            method=method,
        )
        for kind in READINGS[stored]
    ]


def estimate_optimism(reevaluated: Sequence[Reevaluated]) -> float | None:
    """The median over episodes of (the chooser's own estimate of its chosen vectors
    minus the mean of their re-evaluations): the winner's curse, in fitness units.

    Per episode: the mean of ``chosen_mean`` over its rows (each vector's R rows carry
    its estimate, so every vector weighs the same) minus the mean of their fitness.
    Episodes whose chooser gave no estimate are left out; None if none gave one.
    """
    gaps: dict[int, tuple[list[float], list[float]]] = {}
    for r in reevaluated:
        if r.chosen_mean is not None and math.isfinite(r.chosen_mean):
            estimates, values = gaps.setdefault(r.episode, ([], []))
            estimates.append(r.chosen_mean)
            values.append(r.fitness)
    if not gaps:
        return None
    return float(np.median([np.mean(e) - np.mean(v) for e, v in gaps.values()]))


@dataclass(frozen=True)
class TeamTest:
    """A method against the leader at one budget and kind: episode-level U test."""

    entry: TeamEntry
    leader: TeamEntry
    test: stats.UTest | None  # None for the leader itself


def team_tests(entries: Sequence[TeamEntry]) -> list[TeamTest]:
    """At each (kind, budget): the leader (highest median episode value) against every
    other method, exact U tests on the episode values, Holm over those comparisons."""
    out: list[TeamTest] = []
    for key in dict.fromkeys((e.kind, e.at_trials) for e in entries):
        mine = [e for e in entries if (e.kind, e.at_trials) == key and len(e.values) >= 2]
        if not mine:
            continue
        leader = max(mine, key=lambda e: e.median)
        others = [e for e in mine if e is not leader]
        tests = [
            stats.mann_whitney_u(
                e.values, leader.values, name_a=e.run, name_b=leader.run, exact=True
            )
            for e in others
        ]
        adjusted = stats.holm([t.p_value for t in tests])
        out.append(TeamTest(leader, leader, None))
        out += [
            TeamTest(e, leader, stats.with_holm(t, p))
            for e, t, p in zip(others, tests, adjusted, strict=True)
        ]
    return out


@dataclass(frozen=True)
class OwnComparison:
    """gaitopt's own method against the best peer and the best paper method at one
    budget and way of choosing: exact U tests on the episode values, Holm over the two.

    ``peer``/``paper``: the entry with the highest median episode value among the
    other configurations of ``peers`` / among ``fig2``'s methods (None: none stored);
    ``versus_peer``/``versus_paper``: the test of ``own`` against it.
    """

    own: TeamEntry
    peer: TeamEntry | None
    paper: TeamEntry | None
    versus_peer: stats.UTest | None
    versus_paper: stats.UTest | None


def own_comparisons(entries: Sequence[TeamEntry], own: str = OWN_METHOD) -> list[OwnComparison]:
    """An :class:`OwnComparison` per (kind, budget) at which ``own`` has values."""
    out = []
    for mine in entries:
        if not is_own(mine, own) or len(mine.values) < 2:
            continue
        same = [
            e
            for e in entries
            if (e.kind, e.at_trials) == (mine.kind, mine.at_trials) and len(e.values) >= 2
        ]
        peers = [e for e in same if e.group == PEERS_GROUP and not is_own(e, own)]
        paper = [e for e in same if e.group == PAPER_GROUP]
        best = [max(g, key=lambda e: e.median) if g else None for g in (peers, paper)]
        tests = [
            None
            if b is None
            else stats.mann_whitney_u(mine.values, b.values, name_a=own, name_b=b.run, exact=True)
            for b in best
        ]
        done = [t for t in tests if t is not None]
        adjusted = iter(stats.holm([t.p_value for t in done]))
        tests = [None if t is None else stats.with_holm(t, next(adjusted)) for t in tests]
        out.append(OwnComparison(mine, best[0], best[1], tests[0], tests[1]))
    return out


def own_table(entries: Sequence[TeamEntry], own: str = OWN_METHOD) -> str:
    """:func:`own_comparisons` as markdown; empty where ``own`` has no values yet."""
    rows = own_comparisons(entries, own)
    if not rows:
        return ""
    lines = [
        f"| budget | gait chosen by | {own} | best peer | {own} ahead: P(A > B), p, p (Holm) "
        f"| best paper method | {own} ahead: P(A > B), p, p (Holm) |",
        "|---|---|---|---|---|---|---|",
    ]
    named = len({r.own.run for r in rows}) > 1  # configurations of it with other budgets

    def other(e: TeamEntry | None, t: stats.UTest | None) -> str:
        if e is None or t is None:
            return "– | –"
        tests = f"{t.p_a_beats_b:.2f}, {format_p(t.p_value)}, {format_p(t.p_holm)}"
        return f"{e.run}: {e.median:.3f} | {tests}"

    for r in rows:
        lines.append(
            f"| {r.own.at_trials} | {chosen_by(r.own.kind)} | "
            + (f"{r.own.run}: " if named else "")
            + f"{r.own.median:.3f} | "
            f"{other(r.peer, r.versus_peer)} | {other(r.paper, r.versus_paper)} |"
        )
    return "\n".join(lines)


def team_summary(entries: Sequence[TeamEntry]) -> str:
    """Per budget and way of choosing, one line (markdown list): the leader, the methods
    the episode-level test puts behind it (Holm p < :data:`~gaitopt.report.stats.ALPHA`),
    and those it does not separate from it: the candidates a team can choose among."""
    lines = []
    tests = team_tests(entries)
    for key in dict.fromkeys((t.entry.kind, t.entry.at_trials) for t in tests):
        mine = [t for t in tests if (t.entry.kind, t.entry.at_trials) == key]
        leader = mine[0].leader
        behind = [t.entry.run for t in mine if t.test is not None and t.test.p_holm < ALPHA]
        level = [t.entry.run for t in mine if t.test is not None and t.test.p_holm >= ALPHA]
        lines.append(
            f"- {key[1]} trials, {chosen_by(key[0])}: **{leader.run}** leads "
            f"(median {leader.median:.3f}); "
            f"behind it: {', '.join(behind) or 'none'}; "
            f"not separated from it: {', '.join(level) or 'none'}."
        )
    return "\n".join(lines)


def team_table(entries: Sequence[TeamEntry]) -> str:
    """Per budget and way of choosing: each method's episode values and its test
    against the leader (markdown)."""
    lines = [
        "| budget | gait chosen by | method | episodes | median of episode values [quartiles] "
        "| falls in the re-evaluations | its own estimate minus the re-evaluations "
        "| against the leader: p (Holm) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for t in team_tests(entries):
        e = t.entry
        q1, q3 = np.percentile(e.values, [25, 75])
        versus = "**leader**" if t.test is None else format_p(t.test.p_holm)
        lines.append(
            f"| {e.at_trials} | {chosen_by(e.kind)} | {e.run} | {len(e.values)} | "
            f"{e.median:.3f} [{q1:.3f}, {q3:.3f}] | {e.falls} of {e.reevals} | "
            f"{'–' if e.optimism is None else f'{e.optimism:+.3f}'} | {versus} |"
        )
    return "\n".join(lines)


def complete_rules(entries: Sequence[TeamEntry]) -> list[TeamEntry]:
    """``entries`` less the own and common readings at a budget where some method with a
    recommendation there has none of that reading: a fair rule compares every method or
    none (race-cma's own rule is its recommendation, so it is never missing, while
    PGRL's and PSO's need re-evaluations of their own; :func:`missing_note` says which)."""
    drop = set()
    for kind in (OWN, COMMON):
        for at in {e.at_trials for e in entries}:
            want = {e.run for e in entries if (e.kind, e.at_trials) == (RECOMMENDED, at)}
            have = {e.run for e in entries if (e.kind, e.at_trials) == (kind, at)}
            if want - have:
                drop.add((kind, at))
    return [e for e in entries if (e.kind, e.at_trials) not in drop]


RULES = (RECOMMENDED, OWN, COMMON)
"""The columns of :func:`rules_table`: the recommendation, then the two fair rules."""


def rules_table(entries: Sequence[TeamEntry]) -> str:
    """Per budget and method: the median episode value [falls] of its gait chosen by each
    of :data:`RULES`, and whether the episode-level test (:func:`team_tests`, Holm over
    the methods at that budget and rule) puts it behind that rule's leader (markdown);
    empty where neither fair rule has values."""
    if not any(e.kind in (OWN, COMMON) for e in entries):
        return ""
    tests = {
        (t.entry.run, t.entry.kind, t.entry.at_trials): t
        for t in team_tests([e for e in entries if e.kind in RULES])
    }
    found = {(e.run, e.kind, e.at_trials): e for e in entries if e.kind in RULES}
    header = " | ".join(chosen_by(k) for k in RULES)
    lines = [
        f"| budget | method | {header} |",
        "|---|---|" + "---|" * len(RULES),
    ]
    keys = dict.fromkeys((e.at_trials, e.run) for e in entries if e.kind in RULES)
    for at, run in sorted(keys, key=lambda k: k[0]):
        cells = []
        for kind in RULES:
            e = found.get((run, kind, at))
            if e is None:
                cells.append("–")
                continue
            t = tests.get((run, kind, at))
            mark = ""
            if t is not None and t.test is None:
                mark = " **leader**"
            elif t is not None and t.test is not None and t.test.p_holm < ALPHA:
                mark = f" (behind, p {format_p(t.test.p_holm)})"
            cells.append(f"{e.median:.3f} [{e.falls} of {e.reevals} fell]{mark}")
        lines.append(f"| {at} | {run} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def missing_note(missing: Sequence[tuple[str, str, tuple[int, ...], int, float]]) -> str:
    """A markdown list: for each (group, kind, budgets n, trials, core-hours) whose
    re-evaluations are not all stored, the command that makes them and what it costs
    (counted from the stored rows, as ``gaitopt reevaluate --dry-run`` would); empty
    where nothing is missing."""
    lines = []
    for group, kind, at, trials, hours in missing:
        if trials <= 0:
            continue
        lines.append(
            f"- {chosen_by(kind)} ({group}): {trials} re-evaluations missing, about "
            f"{hours:.2g} core-hours at the runs' mean re-evaluation time: `gaitopt reevaluate "
            f"--group {group} --kind {kind} --at {' '.join(map(str, at))}` (with this "
            "page's --db; `--dry-run` first says the same)"
        )
    if not lines:
        return ""
    return "Not yet re-evaluated, so missing from the tables above:\n\n" + "\n".join(lines)


def stored_entries(
    store: Any,
    experiments: list[Any],
    groups: tuple[str, ...] | None = None,
    early: tuple[int, ...] | None = None,
    kinds: tuple[str, ...] | None = None,
) -> list[TeamEntry]:
    """Each method of ``groups`` (default: the team's) at the budgets ``early``
    (default: the team's 200 trials) and at its own budget, each way of choosing its
    gait in ``kinds`` (default: both), where ``gaitopt reevaluate`` (or the protocol)
    stored them."""
    from gaitopt.experiments import reevaluate

    groups = TEAM_GROUPS if groups is None else groups
    early = TEAM_AT_TRIALS if early is None else early
    kinds = reevaluate.KINDS if kinds is None else kinds
    entries = []
    for kind in kinds:
        for at_own_budget in (False, True):
            for e in experiments:
                if e.name not in groups:
                    continue
                for run in e.runs:
                    budget = int(run.identity.get("budget_trials", 0))
                    if run.identity["optimizer"]["method"] == "reference" or not budget:
                        continue
                    for n in (budget,) if at_own_budget else early:
                        if n >= budget and not at_own_budget:
                            continue
                        rows = reevaluate.reevaluated(store, run.name, kind, n)
                        entries += entries_of(
                            kind,
                            rows,
                            run=run.name,
                            at_trials=n,
                            group=e.name,
                            method=run.identity["optimizer"]["method"],
                        )
    return entries
