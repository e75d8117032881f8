"""The paper's findings (Sec. VIII) as tests on stored runs: one verdict per finding.

Each finding of Sec. VIII-A, B and C is a claim about two configurations of one
figure's group ("PGRL 2 outperforms PGRL 1"), or about one configuration's best
individual ("the PSO configurations find a best individual of about 1.6"). A claim
of two configurations is tested twice, two-sided Mann-Whitney U:

- **episodes as the unit**: one value per episode (its median re-evaluated fitness,
  :func:`gaitopt.report.data.episode_medians`), exact p, Holm-adjusted over every
  comparison of that figure's findings (the family);
- **pooled**: all E*K*R re-evaluations, normal approximation, Holm over the same
  family. Its values are not independent (the K individuals of an episode come from
  one search), so it only qualifies a verdict.

The verdict follows the episode-level test (:func:`verdict`): *reproduced* where it
finds the paper's direction (p_Holm < :data:`ALPHA`), *contradicted* where it finds
the opposite one, *not reproduced* otherwise, with what the pooled test alone finds
said beside it. A claim of "no difference" (T_Trans does not matter) or "nearly as
good" (PGRL 2 against PSO 2) is not shown by a U test that finds no difference: it
is tested for equivalence on the same episode values
(:mod:`gaitopt.report.equivalence`: the two one-sided tests within
:data:`~gaitopt.report.equivalence.MARGIN_FITNESS`; non-inferiority for "nearly as
good"), Holm over the group's equivalence claims. *Reproduced* where equivalence is
shown, *contradicted* where the U test finds a difference and equivalence is not
shown, and *no difference found, equivalence not shown* where neither test can tell.
A claim about a best individual's value is
checked against the paper's figure within :data:`BEST_TOLERANCE`; the two robots
differ (docs/reproduction.md), so such a row is a comparison of scales, not a test.

The findings themselves are data, in :mod:`gaitopt.report.paper_findings`. Nothing
here reads a database or draws: the functions take
:class:`gaitopt.report.data.RunData`; ``gaitopt findings`` (cli) reads the store.

The module is over 600 lines because it is one concept, the verdict: the
three kinds of claim share the family, the Holm adjustment and the wording of a
verdict, and each kind is a short function.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from gaitopt.experiments.protocol import Summary
from gaitopt.report import costs, stats
from gaitopt.report import data as rdata
from gaitopt.report import equivalence as equiv
from gaitopt.report import team as teams
from gaitopt.report.paper_findings import BEST_TOLERANCE, PAPER_FINDINGS, Claim, Finding
from gaitopt.report.stats import ALPHA, format_p


@dataclass(frozen=True)
class Side:
    """One configuration's numbers in a finding's row (None where it has no run)."""

    configuration: str
    run: str | None
    episodes_done: int
    episodes_planned: int
    summary: Summary | None
    best_mean: float | None
    episode_medians: tuple[float, ...]


@dataclass(frozen=True)
class Result:
    """A finding with its numbers, tests and verdict.

    Attributes:
        finding: what is tested.
        a, b: the two sides (``b`` None for ``best-about``).
        episodes, pooled: the two U tests of ``a`` against ``b``, Holm-adjusted over
            the group's comparisons (None where a side has no values, or for
            ``best-about``).
        smallest_p: the smallest two-sided exact p the episode counts allow.
        verdict: ``reproduced``, ``not reproduced``, ``contradicted`` or
            ``no verdict yet`` (a side has not finished its episodes).
        note: what qualifies the verdict (the pooled test alone, missing runs).
        equivalence: for a claim of no difference (or not behind), the equivalence
            test of the episode values within the margin, Holm-adjusted over the
            group's such claims (None for other claims, or without values).
    """

    finding: Finding
    a: Side
    b: Side | None
    episodes: stats.UTest | None
    pooled: stats.UTest | None
    smallest_p: float | None
    verdict: str
    note: str
    equivalence: equiv.Equivalence | None = None


EQUIVALENCE_CLAIMS = ("not-behind", "no-difference")
"""The claims an equivalence test decides (non-inferiority for ``not-behind``)."""

UNDECIDED = "no difference found, equivalence not shown"
"""The verdict of an equivalence claim where neither test can tell."""


def side(configuration: str, runs: Mapping[str, rdata.RunData]) -> Side:
    """The numbers of ``configuration`` among ``runs`` (by configuration name)."""
    run = runs.get(configuration)
    if run is None:
        return Side(configuration, None, 0, 0, None, None, ())
    return Side(
        configuration,
        run.name,
        run.episodes_done,
        run.episodes_planned,
        run.result.summary,
        run.result.best_mean,
        tuple(rdata.episode_medians(run)) if run.reevals else (),
    )


def is_complete(s: Side) -> bool:
    """Whether ``s`` has a run that has finished all its planned episodes."""
    return s.run is not None and s.episodes_planned > 0 and s.episodes_done >= s.episodes_planned


def verdict(
    claim: Claim,
    episodes: stats.UTest,
    pooled: stats.UTest | None,
    equivalence: equiv.Equivalence | None = None,
) -> tuple[str, str]:
    """(verdict, note) of a comparison from its Holm-adjusted tests (A = the claim's a).

    The episode-level test decides an ``ahead`` claim; the equivalence test (required
    for ``not-behind`` and ``no-difference``) decides those, the U test only
    contradicting where equivalence is not shown. The pooled test only qualifies a
    verdict that the episode-level tests did not give.
    """
    ep_sig = episodes.p_holm < ALPHA
    a_ahead = episodes.median_a > episodes.median_b
    pooled_note = ""
    if pooled is not None and pooled.p_holm < ALPHA and not ep_sig:
        leader = "A" if pooled.median_a > pooled.median_b else "B"
        if pooled.median_a == pooled.median_b:
            leader = "A" if pooled.p_a_beats_b > 0.5 else "B"
        pooled_note = f"only the pooled test finds a difference: {leader} ahead"
    if claim == "ahead":
        if ep_sig:
            return ("reproduced", "") if a_ahead else ("contradicted", "B ahead")
        return "not reproduced", pooled_note or "no difference found"
    if claim not in EQUIVALENCE_CLAIMS:
        raise ValueError(f"claim {claim!r} is not a comparison")
    if equivalence is None:
        raise ValueError(f"a {claim!r} claim needs its equivalence test")
    within = f"within {equivalence.margin:g}"
    if equiv.shown(equivalence):
        what = "A not behind by the margin" if claim == "not-behind" else "equivalent"
        found = f"; the U test finds {'A' if a_ahead else 'B'} ahead" if ep_sig else ""
        return "reproduced", f"{what} {within}{found}"
    needs = f"shown from {equivalence.smallest_margin:.3f}"
    if ep_sig and (claim == "no-difference" or not a_ahead):
        return "contradicted", f"{'A' if a_ahead else 'B'} ahead; not {within}, {needs}"
    if claim == "not-behind" and ep_sig:  # A found ahead: not behind, whatever the margin
        return "reproduced", "A ahead"
    return UNDECIDED, "; ".join(x for x in (pooled_note, f"not {within}, {needs}") if x)


def _difference(episodes: stats.UTest, pooled: stats.UTest | None) -> tuple[str, str]:
    """("A ahead" / "B ahead" / "", note): what the episode-level U test finds, and what
    the pooled test alone finds where it does not."""
    word, note = verdict("ahead", episodes, pooled)
    if word == "reproduced":
        return "A ahead", ""
    if word == "contradicted":
        return "B ahead", ""
    return "", "" if note == "no difference found" else note


def evaluate(
    findings: Sequence[Finding], runs_by_group: Mapping[str, Mapping[str, rdata.RunData]]
) -> list[Result]:
    """Every finding's numbers, tests and verdict.

    ``runs_by_group``: per group name, its runs by configuration name. Holm's
    adjustment runs over every comparison of one group among ``findings``; one whose
    sides have no values yet counts with p = 1.
    """
    results: dict[str, Result] = {}
    for group in dict.fromkeys(f.group for f in findings):
        runs = runs_by_group.get(group, {})
        members = [f for f in findings if f.group == group]
        tested: list[tuple[Finding, Side, Side, stats.UTest, stats.UTest]] = []
        for f in members:
            a = side(f.a, runs)
            if not f.is_comparison:
                results[f.key] = _best_result(f, a)
                continue
            b = side(f.b, runs)
            if len(a.episode_medians) < 2 or len(b.episode_medians) < 2:
                results[f.key] = Result(
                    f, a, b, None, None, None, "no verdict yet", missing_note(a, b, group)
                )
                continue
            pooled = stats.mann_whitney_u(
                runs[f.a].reeval_fitness, runs[f.b].reeval_fitness, name_a=f.a, name_b=f.b
            )
            episodes = stats.mann_whitney_u(
                a.episode_medians, b.episode_medians, name_a=f.a, name_b=f.b, exact=True
            )
            tested.append((f, a, b, episodes, pooled))
        # The family is every comparison of the group, tested or not: one still
        # waiting for its runs counts with p = 1, so an adjusted p never falls as
        # more runs finish.
        waiting = [1.0] * (sum(f.is_comparison for f in members) - len(tested))
        p_episodes = stats.holm([t[3].p_value for t in tested] + waiting)
        p_pooled = stats.holm([t[4].p_value for t in tested] + waiting)
        equivalent = _equivalences(members, tested)
        for (f, a, b, episodes, pooled), pe, pp in zip(
            tested, p_episodes[: len(tested)], p_pooled[: len(tested)], strict=True
        ):
            episodes = stats.with_holm(episodes, pe)
            pooled = stats.with_holm(pooled, pp)
            floor = stats.smallest_exact_p(episodes.n_a, episodes.n_b)
            same = equivalent.get(f.key)
            if is_complete(a) and is_complete(b):
                word, note = verdict(f.claim, episodes, pooled, same)
            else:
                word, note = "no verdict yet", missing_note(a, b, group)
            results[f.key] = Result(f, a, b, episodes, pooled, floor, word, note, same)
    return [results[f.key] for f in findings]


def _equivalences(
    members: Sequence[Finding], tested: Sequence[tuple[Finding, Side, Side, object, object]]
) -> dict[str, equiv.Equivalence]:
    """By finding key: the equivalence test of each equivalence claim among ``tested``,
    Holm over the group's equivalence claims (one still waiting counts with p = 1)."""
    tests = {
        f.key: equiv.tost(
            a.episode_medians,
            b.episode_medians,
            name_a=f.a,
            name_b=f.b,
            one_sided=f.claim == "not-behind",
        )
        for f, a, b, *_ in tested
        if f.claim in EQUIVALENCE_CLAIMS
    }
    family = sum(f.claim in EQUIVALENCE_CLAIMS for f in members)
    adjusted = stats.holm([t.p_value for t in tests.values()] + [1.0] * (family - len(tests)))
    return {k: equiv.with_holm(t, p) for (k, t), p in zip(tests.items(), adjusted, strict=False)}


def missing_note(a: Side, b: Side | None, group: str) -> str:
    """Which of ``a`` and ``b`` is unfinished or has no run (``group``: its command)."""
    parts = []
    for s in (a, b):
        if s is None:
            continue
        if s.run is None:
            parts.append(f"{s.configuration}: no run (gaitopt experiment {group})")
        elif not is_complete(s):
            parts.append(f"{s.configuration}: {s.episodes_done}/{s.episodes_planned} episodes")
    return "; ".join(parts)


def _best_result(f: Finding, a: Side) -> Result:
    if not is_complete(a) or a.best_mean is None:
        return Result(
            f, a, None, None, None, None, "no verdict yet", missing_note(a, None, f.group)
        )
    close = abs(a.best_mean - f.value) <= BEST_TOLERANCE
    direction = "higher" if a.best_mean > f.value else "lower"
    note = (
        f"paper {f.value:.2f}, within {BEST_TOLERANCE}"
        if close
        else f"{direction} than the paper's {f.value:.2f}"
    )
    return Result(f, a, None, None, None, None, "reproduced" if close else "not reproduced", note)


def runs_by_group(experiments: Sequence[rdata.Experiment]) -> dict[str, dict[str, rdata.RunData]]:
    """Per experiment name, its runs by configuration name (the last run of a name wins)."""
    return {e.name: {r.configuration: r for r in e.runs} for e in experiments}


# --- the page's table -------------------------------------------------------------------------


def format_quartiles(s: Side | None) -> str:
    """``median [q1, q3]`` of one side's re-evaluations (``–`` without values)."""
    if s is None or s.summary is None:
        return "–"
    m = s.summary
    return f"{m.median:.3f} [{m.q1:.3f}, {m.q3:.3f}]"


def result_note(r: Result) -> str:
    """What qualifies ``r``'s verdict, in one sentence (empty where nothing does); for a
    best individual's claim, with our best individual's value."""
    if r.finding.claim == "best-about" and r.a.best_mean is not None:
        best = f"{r.a.configuration}'s best individual {costs.format_number(r.a.best_mean)}"
        return f"{best}: {r.note}" if r.note else best
    return r.note


def markdown_table(results: Sequence[Result]) -> str:
    """The page's findings: a table of verdicts (the claim, A, B, verdict), the notes that
    qualify them, and a table of the numbers (both tests), each one row per finding
    (markdown). Narrow on purpose: each cell holds a name or a number, the words go
    into the notes."""
    lines = [
        "| | the paper says | A | B | verdict |",
        "|---|---|---|---|---|",
    ]
    for r in results:
        f = r.finding
        b = r.b.configuration if r.b is not None else "–"
        lines.append(f"| {f.key} | {f.statement} | {r.a.configuration} | {b} | **{r.verdict}** |")
    notes = [(r.finding.key, result_note(r)) for r in results]
    if any(note for _, note in notes):
        lines.append("")
        lines += [f"- {key}: {note}." for key, note in notes if note]
    lines += [
        "",
        "| | A: median [quartiles] | B: the same | episodes: n, medians A / B "
        "| P(A > B) | p | p (Holm) | pooled: P(A > B) | p (Holm) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        ep, pooled = _test_cells(r.episodes, r.pooled)
        b = "" if r.b is None else format_quartiles(r.b)
        lines.append(
            "| " + " | ".join([r.finding.key, format_quartiles(r.a), b, *ep, *pooled]) + " |"
        )
    return "\n".join(lines)


VERDICTS = ("reproduced", "not reproduced", UNDECIDED, "contradicted", "no verdict yet")
"""Every verdict a finding can get, in the order a tally names them."""


def tally(results: Sequence[Result]) -> str:
    """One line: how many findings got each verdict, and which (their keys)."""
    parts = []
    for word in VERDICTS:
        keys = [r.finding.key for r in results if r.verdict == word]
        if keys:
            parts.append(f"{len(keys)} {word} ({', '.join(keys)})")
    return f"Of {len(results)} findings: " + "; ".join(parts) + "."


def equivalence_table(results: Sequence[Result]) -> str:
    """Per equivalence claim with a test: the shift of A against B, its interval, the
    two one-sided p's and the verdict (markdown); empty where none is tested yet."""
    tested = [r for r in results if r.equivalence is not None]
    if not tested:
        return ""
    lines = [
        "| | the paper says | test | shift A - B [90 % interval] | p: A + m above B, "
        "B + m above A | p (Holm) | margin m | smallest margin shown | verdict |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in tested:
        q = r.equivalence
        test = "non-inferiority (lower test)" if q.one_sided else "TOST (both tests)"
        lines.append(
            f"| {r.finding.key} | {r.finding.label} | {test} | {q.shift:+.3f} "
            f"[{q.low:+.3f}, {q.high:+.3f}] | {format_p(q.p_lower)}, {format_p(q.p_upper)} | "
            f"{format_p(q.p_holm)} | {q.margin:g} | {q.smallest_margin:.3f} | {r.verdict} |"
        )
    return "\n".join(lines)


EQUIVALENCE_NOTE = (
    "A U test that finds no difference does not show that there is none, so a claim of "
    "no difference (C3) or of nearly as good (A8) is tested for what it says: one-sided "
    "Mann-Whitney U tests of the episode values shifted by the margin m (exact p), both "
    "for equivalence, the lower one alone for non-inferiority; Holm over each group's "
    "such claims (one per group here). The margin is "
    f"{equiv.MARGIN_FITNESS:g} in fitness, {equiv.MARGIN_SPEED_MPS * 100:g} cm/s of "
    "walking speed (f = 1 + v / v_max, v_max = 0.5 m/s): 5 % of the 0.2 m/s these gaits "
    "walk, and under a quarter of what separates the paper's methods from random search. "
    "The test shows equivalence within m exactly where the 90 % interval lies inside "
    "(-m, m); the smallest margin shown is what these episodes could have shown. "
    f"*{UNDECIDED}*: neither the U test nor the equivalence test can tell."
)
"""How to read :func:`equivalence_table`, and why its margin."""


POWER = 0.8
"""The power :func:`power_table` sizes each comparison for."""


def power_table(results: Sequence[Result], power: float = POWER) -> str:
    """Per comparison tested with the episode as the unit: the effect measured
    (P(A > B) of the episode values) and the episodes per configuration a two-sided
    U test at :data:`ALPHA` would need to find it with probability ``power``
    (:func:`gaitopt.report.stats.episodes_for_power`; unadjusted), markdown; empty
    where nothing is tested yet."""
    tested = [r for r in results if r.episodes is not None]
    if not tested:
        return ""
    lines = [
        f"| | the paper says | episodes | P(A > B) of the episode values | episodes per "
        f"configuration for power {power} at {ALPHA} (two-sided, unadjusted) | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for r in tested:
        e = r.episodes
        need = stats.episodes_for_power(e.p_a_beats_b, power=power)
        lines.append(
            f"| {r.finding.key} | {r.finding.label} | {e.n_a}/{e.n_b} | "
            f"{e.p_a_beats_b:.2f} | {'– (no effect measured)' if need is None else need} | "
            f"{r.verdict} |"
        )
    return "\n".join(lines)


def power_note(results: Sequence[Result]) -> str:
    """How to read :func:`power_table`: the effect is an estimate, with its spread."""
    e = next(r.episodes for r in results if r.episodes is not None)
    spread = math.sqrt((e.n_a + e.n_b + 1) / (12 * e.n_a * e.n_b))
    return (
        "Noether's approximation for the U test, at the effect each comparison measured; "
        "Holm's adjustment asks for more. The effect is itself an estimate: with "
        f"{e.n_a} against {e.n_b} episodes, P(A > B) has a standard deviation of "
        f"{spread:.2f} where there is no difference, so a count in the hundreds or "
        "thousands says that these episodes show no sign of a difference, not that there "
        "is none."
    )


def family_note(results: Sequence[Result]) -> str:
    """One line per group: how many comparisons Holm ran over, the smallest p possible."""
    lines = []
    for group in dict.fromkeys(r.finding.group for r in results):
        tested = [r for r in results if r.finding.group == group and r.episodes is not None]
        if not tested:
            lines.append(f"- {group}: nothing tested yet.")
            continue
        floor = min(r.smallest_p or 1.0 for r in tested)
        family = sum(r.finding.is_comparison for r in results if r.finding.group == group)
        waiting = (
            ""
            if len(tested) == family
            else f" ({len(tested)} with values; the others count with p = 1)"
        )
        lines.append(
            f"- {group}: Holm over its {family} comparisons{waiting}; the smallest exact two-sided "
            f"p of {tested[0].episodes.n_a} against {tested[0].episodes.n_b} episodes is "
            f"{floor:.2g} before adjustment."
        )
    return "\n".join(lines)


# --- Sec. VIII-C: every parameter set against P1 ------------------------------------------------

PARAMS_GROUP = "params"
"""The group of Sec. VIII-C: P1, P1 plus each candidate, P1 minus each candidate."""

PARAMS_REFERENCE = "P1"
"""The configuration every other one of :data:`PARAMS_GROUP` is compared with."""


@dataclass(frozen=True)
class Against:
    """One configuration against the reference: its numbers, tests and reading.

    Attributes:
        side: its numbers (as in a finding's row).
        episodes: the exact U test of its episode medians against the reference's,
            Holm-adjusted over every other configuration of the group; None until both
            have two episodes re-evaluated.
        pooled: the same over all E*K*R re-evaluations (normal approximation).
        reading: ``ahead of P1``, ``behind P1``, ``level with P1`` (the episode-level
            test), or ``no reading yet`` while either run is unfinished.
        note: what the pooled test alone finds, or which run is unfinished.
    """

    side: Side
    episodes: stats.UTest | None
    pooled: stats.UTest | None
    reading: str
    note: str


def against_reference(
    experiment: rdata.Experiment, reference: str = PARAMS_REFERENCE
) -> tuple[Side, list[Against]]:
    """Every configuration of ``experiment`` but ``reference``, tested against it.

    Not a finding of the paper: Sec. VIII-C states three conclusions (C1 to C3) and
    shows no numbers; this reads every set the group ran. The Holm family is this
    table's comparisons (one per other configuration; one still waiting counts with
    p = 1), so it is stricter than the findings' family of C1 to C3.
    """
    runs = {r.configuration: r for r in experiment.runs}
    ref = side(reference, runs)
    others = [r.configuration for r in experiment.runs if r.configuration != reference]
    tests: dict[str, tuple[stats.UTest, stats.UTest]] = {}
    for name in others:
        a = side(name, runs)
        if len(a.episode_medians) < 2 or len(ref.episode_medians) < 2:
            continue
        episodes = stats.mann_whitney_u(
            a.episode_medians, ref.episode_medians, name_a=name, name_b=reference, exact=True
        )
        pooled = stats.mann_whitney_u(
            runs[name].reeval_fitness, runs[reference].reeval_fitness, name_a=name, name_b=reference
        )
        tests[name] = (episodes, pooled)
    waiting = [1.0] * (len(others) - len(tests))
    p_episodes = iter(stats.holm([e.p_value for e, _ in tests.values()] + waiting))
    p_pooled = iter(stats.holm([q.p_value for _, q in tests.values()] + waiting))
    adjusted = {
        name: (stats.with_holm(e, next(p_episodes)), stats.with_holm(q, next(p_pooled)))
        for name, (e, q) in tests.items()
    }
    rows = []
    for name in others:
        a = side(name, runs)
        episodes, pooled = adjusted.get(name, (None, None))
        if episodes is None or not (is_complete(a) and is_complete(ref)):
            rows.append(
                Against(
                    a, episodes, pooled, "no reading yet", missing_note(a, ref, experiment.name)
                )
            )
            continue
        found, note = _difference(episodes, pooled)
        if found:  # the test finds a difference: say which way
            word = f"{'ahead of' if found == 'A ahead' else 'behind'} {reference}"
        else:
            word = f"level with {reference}"
            note = note.replace("A ahead", f"{name} ahead").replace("B ahead", f"{reference} ahead")
        rows.append(Against(a, episodes, pooled, word, note))
    return ref, rows


def against_table(reference: Side, rows: Sequence[Against]) -> str:
    """The rows of :func:`against_reference` as markdown (a name or a number per cell;
    what qualifies a reading in notes under it), then a line on the family."""
    ref = reference.configuration
    lines = [
        f"| configuration | median [quartiles] | episodes: n, medians A / {ref} "
        f"| P(A > {ref}) | p | p (Holm) | pooled: P(A > {ref}) | p (Holm) | reading |",
        "|---|---|---|---|---|---|---|---|---|",
        f"| {ref} (reference) | {format_quartiles(reference)} | | | | | | | |",
    ]
    notes = []
    for r in rows:
        ep, pooled = _test_cells(r.episodes, r.pooled)
        cells = [r.side.configuration, format_quartiles(r.side), *ep, *pooled, f"**{r.reading}**"]
        lines.append("| " + " | ".join(cells) + " |")
        if r.note:
            notes.append(f"- {r.side.configuration}: {r.note}.")
    if notes:
        lines += ["", *notes]
    lines.append(
        f"\nHolm over this table's {len(rows)} comparisons (stricter than the findings' "
        "family, so a finding above can be reproduced where its row here reads level); the "
        "reading follows the episode-level test, as a verdict does. A set with a parameter "
        "added that reads ahead gains from searching it; a set with one removed that reads "
        "behind loses by leaving it at the hand-tuned value, and one that reads level does "
        "not show that the parameter matters (the paper's conclusion for T_Trans)."
    )
    return "\n".join(lines)


def page(
    experiments: Sequence[rdata.Experiment],
    findings: Sequence[Finding] = PAPER_FINDINGS,
    team: Sequence[teams.TeamEntry] = (),
    extra: Mapping[str, tuple[int, float]] | None = None,
    sections: Sequence[str] = (),
    team_missing: str = "",
) -> str:
    """What ``gaitopt findings`` prints: the findings table, the families, the team's
    table (where ``team`` has entries) with each method by its own rule and by the
    common rule, ``team_missing`` (:func:`gaitopt.report.team.missing_note`), Sec.
    VIII-C's table, ``sections`` (markdown, each with its heading) and the runs
    (``extra``: see :func:`gaitopt.report.costs.costs_table`)."""
    results = evaluate(findings, runs_by_group(experiments))
    parts = ["## Findings\n\n" + markdown_table(results), tally(results), family_note(results)]
    same = equivalence_table(results)
    if same:
        parts.append("### Equivalence where the paper claims no difference\n\n" + same)
        parts.append(EQUIVALENCE_NOTE)
    sizes = power_table(results)
    if sizes:
        parts.append("### How many episodes each comparison would need\n\n" + sizes)
        parts.append(power_note(results))
    if team:
        parts.append(
            "## Which method should a team use\n\n"
            + teams.team_table(team)
            + "\n\n"
            + teams.team_summary(team)
            + "\n\n"
            + teams.READING_NOTE
        )
        rules = teams.rules_table(team)
        if rules:
            parts.append(
                "### Each method by its own rule and by one rule for all\n\n"
                + rules
                + "\n\n"
                + teams.RULES_NOTE
            )
        own = teams.own_table(team)
        if own:
            parts.append(
                f"### gaitopt's own method ({teams.OWN_METHOD}) against the best of the others\n\n"
                + own
            )
    if team_missing:
        parts.append(team_missing)
    params = next((e for e in experiments if e.name == PARAMS_GROUP), None)
    if params is not None and any(r.configuration == PARAMS_REFERENCE for r in params.runs):
        reference, rows = against_reference(params)
        if reference.summary is None and all(r.side.summary is None for r in rows):
            body = (
                f"Nothing to read yet: no run of {PARAMS_GROUP} has finished an episode "
                f"(the table compares each of its {len(rows)} other sets with "
                f"{PARAMS_REFERENCE} once they have)."
            )
        else:
            body = against_table(reference, rows)
        parts.append(f"## Sec. VIII-C: every parameter set against {PARAMS_REFERENCE}\n\n" + body)
    parts += sections
    parts.append("## The runs\n\n" + costs.costs_table(experiments, extra))
    return "\n\n".join(parts)


def _test_cells(
    episodes: stats.UTest | None, pooled: stats.UTest | None
) -> tuple[list[str], list[str]]:
    """A comparison's cells: the episode-level test (episodes, medians, P(A > B), p,
    p Holm) and the pooled one (P(A > B), p Holm); dashes where a test is missing."""
    e, q = episodes, pooled
    ep = (
        ["–"] * 4
        if e is None
        else [
            f"{e.n_a}/{e.n_b}, {e.median_a:.3f} / {e.median_b:.3f}",
            f"{e.p_a_beats_b:.2f}",
            format_p(e.p_value),
            format_p(e.p_holm),
        ]
    )
    return ep, ["–"] * 2 if q is None else [f"{q.p_a_beats_b:.3f}", format_p(q.p_holm)]
