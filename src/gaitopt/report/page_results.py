"""The results sections of an experiment's page: the runs and how long they took, the
box plots' table with the pairwise U tests (on re-evaluations, then on episodes),
each optimiser's own recommendation re-evaluated, Fig. 5's caption, and the
configurations as stored."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from gaitopt.experiments.protocol import summarize
from gaitopt.experiments.store import Store
from gaitopt.report import data as rdata
from gaitopt.report import html_parts as h
from gaitopt.report import stats
from gaitopt.report.page_answer import MIN_EPISODES

if TYPE_CHECKING:
    from gaitopt.report.box_figure import BoxLayout


def episodes_done(run: rdata.RunData) -> tuple[int, int]:
    """A run's episodes (done, planned) as every table writes them.

    A search counts its episodes from the store. The hand-tuned reference has no
    search: it is stored as one episode of E x K x R repetitions, and counted as the
    episode-level test counts it, in groups of K x R repetitions
    (:func:`~gaitopt.report.data.episode_medians`): done, the groups complete.
    """
    if not run.is_reference:
        return run.episodes_done, run.episodes_planned
    protocol = run.identity.get("protocol", {})
    group = int(protocol.get("top_k", 1)) * int(protocol.get("reevals", 1))
    return min(run.episodes_planned, len(run.reevals) // max(1, group)), run.episodes_planned


def episodes_text(run: rdata.RunData) -> str:
    """``done/planned`` (:func:`episodes_done`), written the same way in every table."""
    done, planned = episodes_done(run)
    return f"{done}/{planned}"


def runs_section(experiment: rdata.Experiment) -> str:
    rows = []
    for r in experiment.runs:
        reference = r.is_reference
        protocol = r.identity.get("protocol", {})
        planned = r.episodes_planned * protocol.get("top_k", 0) * protocol.get("reevals", 0)
        rows.append(
            [
                h.esc(r.label),
                f"<code>{h.esc(r.name)}</code>",
                episodes_text(r),
                "–" if reference else f"{r.n_search}",
                f"{len(r.reevals)}/{planned}",
                h.duration(r.elapsed_s),
                h.duration(r.trial_seconds),
                h.esc(r.first_utc or "–"),
                h.esc(r.last_utc or "–"),
            ]
        )
    total_trials = sum(r.trial_seconds for r in experiment.runs)
    return (
        "<h2>Runs and how long they took</h2>"
        + h.table(
            [
                "configuration",
                "run",
                "episodes done",
                "search trials",
                "re-evaluations",
                "wall time",
                "trial time",
                "first trial (UTC)",
                "last trial (UTC)",
            ],
            rows,
            left=2,
        )
        + '<p class="note">Wall time: from the start of a run\'s first trial to the end of '
        "its last, pauses included. Trial time: the trials' own durations added up over all "
        f"workers ({h.duration(total_trials)} for the whole experiment).</p>"
    )


def box_section(experiment: rdata.Experiment, image: str) -> str:
    from gaitopt.report.box_figure import DOTS_BELOW_N, box_layout

    layout = box_layout(experiment)
    split = layout.split
    rows = []
    no_notch = []
    for r, box in zip(experiment.runs, layout.boxes, strict=True):
        s = summarize(r.reeval_fitness)
        if s is None:
            rows.append([h.esc(r.label), "0"] + ["–"] * 7)
            continue
        if box.values.size and not box.notched:
            no_notch.append(f"{h.esc(r.label)} (n = {box.values.size})")
        falls = sum(1 for v in r.reeval_fitness if v < 1.0)
        rows.append(
            [
                h.esc(r.label),
                str(s.n),
                h.num(s.median),
                h.num(s.q1),
                h.num(s.q3),
                f"[{h.num(s.notch_low)}, {h.num(s.notch_high)}]",
                h.num(s.mean),
                f"{falls} ({100.0 * falls / s.n:.0f} %)",
                h.num(r.result.best_mean),
            ]
        )
    summary = h.table(
        [
            "configuration",
            "n",
            "median",
            "q1",
            "q3",
            "notch",
            "mean",
            "falls (f < 1)",
            "best individual (mean)",
        ],
        rows,
    )
    box_note = (
        "One box per configuration over its E·K·R re-evaluations"
        + (
            " that reached d_exp (f ≥ 1); the others (f &lt; 1: a fall or the time limit) "
            "are counted in red below each box, so that the axis shows the differences "
            "among the walks (the table below is over all n, falls included)"
            if split
            else ""
        )
        + ": median, quartiles, whiskers at 1.5 IQR; "
        + _dots_note(layout, DOTS_BELOW_N)
        + "Notch: median ± 1.57 "
        "IQR / √n (boxes whose notches do not overlap differ at about the 5 % level if "
        "the values were independent, which the re-evaluations of one search are not: "
        "the tests on episodes below decide), drawn only where it lies inside the box. "
    )
    if no_notch:
        box_note += (
            "Drawn without a notch, as it would reach past the quartiles (few values or "
            f"a narrow box) and say nothing the box does not: {', '.join(no_notch)}; "
            "the table gives it all the same."
        )
    else:
        box_note += "Every box here has its notch."
    return (
        "<h2>Re-evaluated fitness (box plots)</h2>"
        + image
        + f'<p class="note">{box_note}</p>'
        + summary
        + "<h3>Pairwise comparison</h3>"
        + _tests_section(experiment)
    )


NO_REEVALS_YET = (
    "No box plots yet: no episode has been re-evaluated (the protocol re-evaluates an "
    "episode's K best individuals R times once its search ends). The search so far is "
    "in Fig. 5 below."
)
"""What the page says in place of the box plots while no run has re-evaluations."""

MIN_EPISODES_FOR_TEST = MIN_EPISODES
"""The episode-level U test is shown only between configurations with this many."""


def _dots_note(layout: BoxLayout, below: int) -> str:
    """What the caption says of the dots and the legends of the box plot."""
    boxes = layout.boxes
    dotted = [b for b in boxes if b.dots]
    many = [b for b in boxes if b.n >= below]
    if not dotted:
        note = f"with {below} values or more a box shows no dots (they would hide it). "
    else:
        note = f"with fewer than {below} values every value is a dot" + (
            ", coloured by its episode (the key beside the plot)" if layout.episode_key else ""
        )
        note += (
            f"; at {below} or more (here {len(many)} box{'es' if len(many) != 1 else ''}) "
            "none, as they would hide the box. "
            if many
            else ". "
        )
    if layout.legend:
        note += "Colours of the boxes as the legend says. "
    return note


def _tests_section(experiment: rdata.Experiment) -> str:
    """The U tests on re-evaluations, then on episodes where there are enough of them.

    Every note is computed from the values tested: the sizes, the smallest p the
    episode counts allow, which configurations were left out and why.
    """
    samples = {r.label: r.reeval_fitness for r in experiment.runs}
    tests = stats.pairwise(samples)
    if not tests:
        return '<p class="note">Pairwise tests need two configurations with values.</p>'
    episodes = {r.label: rdata.episode_medians(r) for r in experiment.runs if r.reevals}
    enough = {k: v for k, v in episodes.items() if len(v) >= MIN_EPISODES_FOR_TEST}
    few = [f"{h.esc(k)} ({len(v)})" for k, v in episodes.items() if len(v) < MIN_EPISODES_FOR_TEST]
    shown_episodes = len(enough) >= 2
    episode_tests = stats.pairwise(enough, exact=True) if shown_episodes else []
    agreed = {(t.a, t.b) for t in episode_tests if t.p_holm < 0.05}
    independence = (
        "These count every re-evaluation as independent, but the K·R of one episode come "
        "from one search: "
        + (
            "the next table, one value per episode, is the fairer test."
            if shown_episodes
            else "with one episode per configuration they compare two searches, not two methods."
        )
    )
    parts = [
        _tests_table(tests, "n A / B", agreed=agreed),
        '<p class="note">Two-sided Mann-Whitney U tests of the re-evaluated fitness, '
        "normal approximation with tie and continuity correction; p (Holm): adjusted over "
        f"the {len(tests)} pair{'s' if len(tests) != 1 else ''} of this figure, bold only "
        "where it is below 0.05 and the test on episodes below agrees (its p (Holm) below "
        f"0.05 too){_disagree(tests, agreed, shown_episodes)}. P(A &gt; B): the "
        "probability that a re-evaluation of A beats one of B "
        f"(ties half), 0.5 = no difference; r = 2 P(A &gt; B) − 1. {independence}</p>",
        "<h3>Episodes as the unit</h3>",
    ]
    if not shown_episodes:
        parts.append(
            '<p class="note">Not shown: the test with the episode as the unit needs at '
            f"least {MIN_EPISODES_FOR_TEST} episodes with re-evaluations in each of two "
            f"configurations, and here there are: {', '.join(few)}. Run more episodes "
            "(<code>gaitopt experiment ... --episodes N</code>) and report again.</p>"
        )
        return "".join(parts)
    sizes = sorted({len(v) for v in enough.values()})
    floor = min(stats.smallest_exact_p(t.n_a, t.n_b) for t in episode_tests)
    each = (
        f"E = {sizes[0]} episodes in each configuration"
        if len(sizes) == 1
        else f"{sizes[0]} to {sizes[-1]} episodes per configuration"
    )
    reach = f" (smallest for any pair here: {floor:.2g}" + (
        "; no pair can reach p &lt; 0.05)" if floor >= 0.05 else ")"
    )
    left_out = (
        f" Left out, with fewer than {MIN_EPISODES_FOR_TEST} episodes: {', '.join(few)}."
        if few
        else ""
    )
    parts += [
        _tests_table(episode_tests, "episodes A / B"),
        '<p class="note">The same tests on one value per episode, its median '
        "re-evaluated fitness (the hand-tuned reference: groups of K·R repetitions); "
        f"exact p where nothing ties. With {each} the smallest possible two-sided p is "
        f"2 / C(n_A + n_B, n_A) before Holm's adjustment{reach}.{left_out}</p>",
    ]
    return "".join(parts)


def _disagree(tests: list[stats.UTest], agreed: set[tuple[str, str]], episodes: bool) -> str:
    """What the note says of pooled p values below 0.05 left unbold."""
    unbold = [t for t in tests if t.p_holm < 0.05 and (t.a, t.b) not in agreed]
    if not unbold:
        return ""
    if not episodes:
        return (
            f"; here there is no test on episodes, so none of the {len(unbold)} below 0.05 is bold"
        )
    return f"; {len(unbold)} below 0.05 that the episode-level test does not confirm are plain"


def _tests_table(
    tests: list[stats.UTest], sizes: str, *, agreed: set[tuple[str, str]] | None = None
) -> str:
    """The pairwise U tests as a table; ``sizes``: the header of the sample sizes;
    ``agreed``: the pairs whose p (Holm) may be bold (None: every pair)."""
    rows = [
        [
            h.esc(t.a),
            h.esc(t.b),
            f"{t.n_a} / {t.n_b}",
            h.num(t.median_a) + " / " + h.num(t.median_b),
            h.num(t.u_a, 1),
            h.num(t.z, 2),
            h.p_value(t.p_value),
            h.p_value(t.p_holm, mark=agreed is None or (t.a, t.b) in agreed),
            h.num(t.p_a_beats_b, 2),
            h.num(t.rank_biserial, 2),
        ]
        for t in tests
    ]
    header = ["A", "B", sizes, "median A / B", "U_A", "z", "p", "p (Holm)", "P(A > B)"]
    return h.table([*header, "rank-biserial r"], rows, left=2)


RECOMMENDED_NOTE = (
    "The box plots re-evaluate the protocol's K best individuals by mean fitness (the "
    "paper's rule); for an optimiser that samples each vector once or a few times these "
    "are its luckiest trials. This table re-evaluates what each optimiser itself "
    "recommends after n trials (<code>gaitopt reevaluate</code>: one vector per episode, "
    "R trials with fresh seeds): the gait it would hand a team. One value per episode, "
    "the mean of its R re-evaluations; its own estimate minus them is the median over "
    "the episodes, positive where it promises more than the gait does again."
)


def recommended_section(experiment: rdata.Experiment, store: Store) -> str:
    """Each optimiser's own recommendation, re-evaluated (empty before gaitopt reevaluate)."""
    from gaitopt.experiments import reevaluate
    from gaitopt.report import team

    rows = []
    for r in experiment.runs:
        extra = store.extra_reevals(r.name, kind=reevaluate.RECOMMENDED)
        for n in sorted({e.at_trials for e in extra}):
            found = reevaluate.reevaluated(store, r.name, reevaluate.RECOMMENDED, n)
            values = team.episode_values(reevaluate.RECOMMENDED, found)
            q1, median, q3 = np.percentile(values, [25, 50, 75])
            optimism = team.estimate_optimism(found)
            rows.append(
                [
                    h.esc(r.label),
                    f"<code>{h.esc(r.name)}</code>",
                    str(n),
                    str(len(values)),
                    f"{median:.3f} [{q1:.3f}, {q3:.3f}]",
                    f"{sum(f.fell for f in found)} of {len(found)}",
                    "–" if optimism is None else f"{optimism:+.3f}",
                ]
            )
    if not rows:
        return ""
    header = [
        "configuration",
        "run",
        "after n trials",
        "episodes",
        "median [quartiles] of the episodes",
        "falls",
        "its own estimate minus the re-evaluations",
    ]
    return (
        "<h3>Each optimiser's own recommendation, re-evaluated</h3>"
        + h.table(header, rows, left=2)
        + f'<p class="note">{RECOMMENDED_NOTE}</p>'
    )


def fig5_note(runs: list[rdata.RunData], limits: tuple[float, float]) -> str:
    """Fig. 5's caption, from the runs drawn: what is clipped, where the line falls."""
    from gaitopt.report import figures

    lo, hi = limits
    values = [p.fitness for r in runs for pts in r.search.values() for p in pts] + [
        v for r in runs for v in r.reeval_fitness
    ]
    clipped = sum(1 for v in values if not lo <= v <= hi)
    falling = [h.esc(r.label) for r in runs if figures.running_best_falls(r)]
    note = (
        "Every search trial of every episode, trials numbered from 1: dots for trials that "
        "reached d_exp, crosses for falls, open squares for trials that ended short of "
        "d_exp without a fall (the time limit; a robot stopped); the line is the running "
        "best, the best mean fitness of any vector tried so far; the diamond is the "
        "episode's best individual re-evaluated (mean, bar from min to max). All runs share "
        f"one y axis, {lo:.2f} to {hi:.2f}"
    )
    note += (
        f"; {clipped} value{'s' if clipped != 1 else ''} outside it (beyond 3 IQR of all "
        "values) drawn at its edge as open triangles. "
        if clipped
        else ", which holds every value. "
    )
    note += (
        "The running best can fall: a vector that is tried again (sequential sampling; "
        "random search's repeats) counts with the mean of all its trials, so when the "
        "leader scores lower on a repeat its mean drops, and the line with it, to the new "
        "best mean. "
    )
    note += (
        f"It falls in: {', '.join(falling)}."
        if falling
        else "In these runs it never does (no leader was tried again for less)."
    )
    return note


def configs_section(experiment: rdata.Experiment) -> str:
    parts = ["<h2>Configurations</h2>"]
    parts.append(f'<p class="note">From <code>{h.esc(experiment.source)}</code>.</p>')
    source = Path(experiment.source)
    if source.is_file():
        text = source.read_text(encoding="utf-8", errors="replace")
        parts.append(f"<details><summary>the file</summary><pre>{h.esc(text)}</pre></details>")
    for r in experiment.runs:
        parts.append(
            f"<details><summary>{h.esc(r.label)}: <code>{h.esc(r.name)}</code> as stored</summary>"
            f"<pre>{h.esc(json.dumps(r.identity, indent=2, sort_keys=True))}</pre></details>"
        )
    return "".join(parts)


# --- the page ------------------------------------------------------------------------------
