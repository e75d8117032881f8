"""The sentence each experiment's page opens with: which configuration leads, by how
much, and how sure that is by the test with the episode as its unit.

The lead is by median re-evaluated fitness; "how sure" is the Mann-Whitney U test
(exact where nothing ties) on one value per episode (its median re-evaluation),
Holm-adjusted over the page's pairs: the test the page's "Episodes as the unit"
table shows. The pooled test on re-evaluations counts the K x R of one search as
independent; the answer names it only to say why it is not used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitopt.report import data as rdata
from gaitopt.report import stats

MIN_EPISODES = 2
"""Episodes each of two configurations needs for the episode-level test."""


@dataclass(frozen=True)
class Answer:
    """Who leads and how sure that is.

    Attributes:
        leader, runner_up: the configurations' labels (highest and second-highest
            median re-evaluated fitness); runner_up None with one configuration.
        median_leader, median_runner_up: those medians (fitness).
        p_beats: P(a re-evaluation of the leader beats one of the runner-up).
        episode_test: the episode-level test of leader against runner-up (Holm over
            every pair with enough episodes), None where either has fewer than
            ``MIN_EPISODES``.
        smallest_p: the smallest two-sided p that test's episode counts allow (at
            least ``MIN_EPISODES`` each where either has fewer).
        episodes_leader, episodes_runner_up: how many episodes each has (the hand-tuned
            reference's groups of K x R, :func:`~gaitopt.report.data.episode_medians`).
        ahead_of: configurations the leader is ahead of at Holm p < 0.05 by episodes.
        others: how many other configurations were compared.
    """

    leader: str
    runner_up: str | None
    median_leader: float
    median_runner_up: float | None
    p_beats: float | None
    episode_test: stats.UTest | None
    smallest_p: float | None
    ahead_of: tuple[str, ...]
    others: int
    episodes_leader: int = 0
    episodes_runner_up: int = 0


def answer(experiment: rdata.Experiment) -> Answer | None:
    """The page's answer; None where no configuration has re-evaluations yet."""
    runs = [r for r in experiment.runs if r.reeval_fitness]
    if not runs:
        return None
    medians = {r.label: float(np.median(r.reeval_fitness)) for r in runs}
    ranked = sorted(runs, key=lambda r: medians[r.label], reverse=True)
    lead = ranked[0]
    if len(ranked) == 1:
        return Answer(
            lead.label, None, medians[lead.label], None, None, None, None, (), 0,
            len(rdata.episode_medians(lead)),
        )  # fmt: skip
    second = ranked[1]
    pooled = stats.mann_whitney_u(
        lead.reeval_fitness, second.reeval_fitness, name_a=lead.label, name_b=second.label
    )
    episodes = {r.label: rdata.episode_medians(r) for r in runs}
    enough = {k: v for k, v in episodes.items() if len(v) >= MIN_EPISODES}
    tests = stats.pairwise(enough, exact=True) if len(enough) >= 2 else []
    against: dict[str, stats.UTest] = {}
    for t in tests:  # each pair once, as leader against the other
        if t.a == lead.label:
            against[t.b] = t
        elif t.b == lead.label:
            against[t.a] = _flipped(t)
    test = against.get(second.label)
    counts = len(episodes[lead.label]), len(episodes[second.label])
    smallest = stats.smallest_exact_p(*(max(MIN_EPISODES, n) for n in counts))
    ahead = tuple(k for k, t in against.items() if t.p_holm < 0.05 and t.median_a > t.median_b)
    return Answer(
        lead.label,
        second.label,
        medians[lead.label],
        medians[second.label],
        pooled.p_a_beats_b,
        test,
        smallest,
        ahead,
        len(runs) - 1,
        *counts,
    )


def _flipped(t: stats.UTest) -> stats.UTest:
    return stats.UTest(
        a=t.b,
        b=t.a,
        n_a=t.n_b,
        n_b=t.n_a,
        u_a=t.n_a * t.n_b - t.u_a,
        z=-t.z,
        p_value=t.p_value,
        p_holm=t.p_holm,
        p_a_beats_b=1.0 - t.p_a_beats_b,
        rank_biserial=-t.rank_biserial,
        median_a=t.median_b,
        median_b=t.median_a,
    )


def _episodes(n: int) -> str:
    return f"{n} episode{'s' if n != 1 else ''}"


def answer_html(found: Answer | None) -> str:
    """The answer as the page's opening paragraph (HTML)."""
    import html

    if found is None:
        return ""
    e = html.escape
    lead = f"<b>{e(found.leader)}</b>"
    if found.runner_up is None:
        return (
            f'<p class="answer">Only {lead} has re-evaluations yet (median fitness '
            f"{found.median_leader:.3f}): nothing to compare it with.</p>"
        )
    gap = found.median_leader - found.median_runner_up
    head = (
        f"{lead} leads: median re-evaluated fitness {found.median_leader:.3f} against "
        f"{found.median_runner_up:.3f} for {e(found.runner_up)}, the next best "
        f"({gap:+.3f}); a re-evaluation of {e(found.leader)} beats one of "
        f"{e(found.runner_up)} with probability {found.p_beats:.2f}."
    )
    t = found.episode_test
    if t is None:
        sure = (
            " <b>How sure: not testable yet.</b> There "
            f"{'is' if found.episodes_leader == 1 else 'are'} "
            f"{_episodes(found.episodes_leader)} of {e(found.leader)} and "
            f"{found.episodes_runner_up} of {e(found.runner_up)}; the test with the episode "
            f"as its unit needs at least {MIN_EPISODES} each, and even at {MIN_EPISODES} each the "
            f"smallest p it can give is {found.smallest_p:.2g}. The re-evaluations of one "
            "episode all come from one search, so the pooled test below compares searches, "
            "not methods. Run more episodes (<code>gaitopt experiment ... --episodes N</code>)."
        )
    else:
        p = stats.format_p(t.p_holm)
        counts = f"{t.n_a} episodes each" if t.n_a == t.n_b else f"{t.n_a} and {t.n_b} episodes"
        if t.p_holm < 0.05:
            verdict = (
                f" <b>How sure: the lead is a finding</b> by the test on episodes ({counts}, "
                f"one value per episode): U test p = {p} (Holm over the page's pairs)."
            )
        else:
            floor = (
                f"; too few episodes to tell: with {t.n_a} and {t.n_b} the test cannot give "
                f"a p below {found.smallest_p:.2g}, whatever the values, so it cannot reach "
                "0.05 (run more episodes, <code>gaitopt experiment ... --episodes N</code>)"
                if found.smallest_p is not None and found.smallest_p >= 0.05
                else ""
            )
            verdict = (
                f" <b>How sure: not separable</b> from {e(found.runner_up)} by the test on "
                f"episodes ({counts}, one value per episode): U test p = {p} (Holm over the "
                f"page's pairs){floor}. Read the lead as a tendency, not a finding."
            )
        sure = verdict
        if found.others > 1:
            sure += (
                f" By the same test it is ahead of {len(found.ahead_of)} of the "
                f"{found.others} others at p &lt; 0.05"
                + (f" ({', '.join(e(a) for a in found.ahead_of)})." if found.ahead_of else ".")
            )
    return f'<p class="answer">{head}{sure}</p>'
