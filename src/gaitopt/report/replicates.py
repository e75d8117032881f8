"""One configuration run twice: a control for the tests of the findings.

Some configurations appear in two groups under two names, for example fig2's
``pgrl2`` and params' ``P1`` (PGRL 2 on P1 from the hand-tuned gait), or fig3's
``pgrl-pr`` and fig2's ``pgrl``. Their identities
(:meth:`gaitopt.experiments.config.Configuration.identity`) are equal but for the
name, so they differ only in their seeds: whatever a test finds between them is
one search against another, never one method against another. Tested as a finding
is tested (the exact U test on the episode medians, and the pooled test over all
E*K*R re-evaluations, :mod:`gaitopt.report.findings`), each such pair shows how
often and how strongly each test separates two searches of one configuration.

Each pair is one control, so its p-values are not adjusted: a separation at 5 % is
a false alarm by construction. Nothing here reads a database.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from gaitopt.report import data as rdata
from gaitopt.report import stats
from gaitopt.report.findings import Side, format_quartiles, is_complete, missing_note, side
from gaitopt.report.stats import ALPHA, format_p

HEADING = "One configuration run twice (a control)"
"""The section's heading on the page."""


@dataclass(frozen=True)
class Replicate:
    """Two runs of one configuration, from two groups, and what the tests find.

    Attributes:
        group_a, group_b: the groups the runs belong to (``fig3``, ``fig2``).
        a, b: their numbers, as in a finding's row.
        episodes: the exact U test of a's episode medians against b's (unadjusted);
            None until both have two episodes re-evaluated.
        pooled: the same over all E*K*R re-evaluations (normal approximation).
        reading: ``level``, ``separated by the episodes`` or ``separated by the
            pooled test only`` (both runs finished), or ``no reading yet``.
        note: which run is unfinished, where one is.
    """

    group_a: str
    group_b: str
    a: Side
    b: Side
    episodes: stats.UTest | None
    pooled: stats.UTest | None
    reading: str
    note: str


def same_configuration(identity_a: Mapping[str, Any], identity_b: Mapping[str, Any]) -> bool:
    """Whether two stored identities are equal but for the configuration's name."""

    def key(identity: Mapping[str, Any]) -> str:
        return json.dumps({k: v for k, v in identity.items() if k != "name"}, sort_keys=True)

    return key(identity_a) == key(identity_b)


def pairs(
    experiments: Sequence[rdata.Experiment],
) -> list[tuple[tuple[str, rdata.RunData], tuple[str, rdata.RunData]]]:
    """Every pair of runs, in different groups, of one configuration: ((group, run),
    (group, run)), in the order the runs are stored."""
    runs = [(e.name, r) for e in experiments for r in e.runs]
    return [
        (x, y)
        for x, y in itertools.combinations(runs, 2)
        if x[0] != y[0] and same_configuration(x[1].identity, y[1].identity)
    ]


def reading(episodes: stats.UTest, pooled: stats.UTest, alpha: float = ALPHA) -> str:
    """What the two tests say of one pair, both runs finished (p unadjusted)."""
    if episodes.p_value < alpha:
        return "separated by the episodes"
    if pooled.p_value < alpha:
        return "separated by the pooled test only"
    return "level"


def replicates(experiments: Sequence[rdata.Experiment]) -> list[Replicate]:
    """Every pair of :func:`pairs`, with its tests and reading."""
    out = []
    for (group_a, run_a), (group_b, run_b) in pairs(experiments):
        a = side(run_a.configuration, {run_a.configuration: run_a})
        b = side(run_b.configuration, {run_b.configuration: run_b})
        if len(a.episode_medians) < 2 or len(b.episode_medians) < 2:
            episodes = pooled = None
        else:
            names = {"name_a": a.configuration, "name_b": b.configuration}
            episodes = stats.mann_whitney_u(
                a.episode_medians, b.episode_medians, exact=True, **names
            )
            pooled = stats.mann_whitney_u(run_a.reeval_fitness, run_b.reeval_fitness, **names)
        if episodes is None or pooled is None or not (is_complete(a) and is_complete(b)):
            waiting = "; ".join(
                n for n in (missing_note(a, None, group_a), missing_note(b, None, group_b)) if n
            )
            out.append(
                Replicate(group_a, group_b, a, b, episodes, pooled, "no reading yet", waiting)
            )
            continue
        out.append(
            Replicate(group_a, group_b, a, b, episodes, pooled, reading(episodes, pooled), "")
        )
    return out


NOTE = (
    "Each pair is one configuration under two names (its identity equal but for the "
    "name), so only the seeds differ; p is not adjusted (each pair is one control), "
    "and a separation at 5 % is a false alarm by construction. A difference between "
    "two configurations that only the pooled test finds, with an effect no larger than "
    "one seen here, cannot be told from one search against another."
)


def table(rows: Sequence[Replicate]) -> str:
    """The pairs as markdown (a name or a number per cell; what keeps a pair from a
    reading in notes under it), then :data:`NOTE`."""
    lines = [
        "| A (group) | B (group) | A: median [quartiles] | B: the same "
        "| episodes: n, medians A / B | P(A > B) | p | pooled: P(A > B) | p | reading |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    notes = []
    for r in rows:
        e, q = r.episodes, r.pooled
        ep = (
            ["–"] * 3
            if e is None
            else [
                f"{e.n_a}/{e.n_b}, {e.median_a:.3f} / {e.median_b:.3f}",
                f"{e.p_a_beats_b:.2f}",
                format_p(e.p_value),
            ]
        )
        pooled = ["–"] * 2 if q is None else [f"{q.p_a_beats_b:.3f}", format_p(q.p_value)]
        cells = [
            f"{r.a.configuration} ({r.group_a})",
            f"{r.b.configuration} ({r.group_b})",
            format_quartiles(r.a),
            format_quartiles(r.b),
            *ep,
            *pooled,
            f"**{r.reading}**",
        ]
        lines.append("| " + " | ".join(cells) + " |")
        if r.note:
            notes.append(f"- {r.a.configuration} and {r.b.configuration}: {r.note}.")
    return "\n".join(lines) + "\n\n" + ("\n".join(notes) + "\n\n" if notes else "") + NOTE
