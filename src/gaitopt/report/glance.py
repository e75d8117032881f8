"""The study at a glance: each finding of the paper, its effect with an interval, its verdict.

One row per finding of :data:`gaitopt.report.paper_findings.PAPER_FINDINGS`, from the
results of :func:`gaitopt.report.findings.evaluate`:

- a comparison of two configurations: the shift A - B of their episode values (the
  Hodges-Lehmann estimate, in fitness) with its exact 95 % interval (Moses,
  :func:`gaitopt.report.equivalence.shift_interval`), and the Holm-adjusted p of the
  episode-level U test that decides the verdict;
- a best individual's value ("about 1.6"): our best individual's re-evaluated mean
  minus the paper's figure, without an interval (a comparison of two robots' scales).

:func:`markdown_table` writes the page's short verdict table, :func:`draw` the picture
(matplotlib, imported there only). Nothing here reads a store.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from gaitopt.fitness import V_MAX_MPS
from gaitopt.report import equivalence as equiv
from gaitopt.report.findings import UNDECIDED, Result
from gaitopt.report.stats import format_p

LEVEL = 0.95
"""The two-sided level of each shift's interval."""

Kind = Literal["shift", "best", "none"]


@dataclass(frozen=True)
class Glance:
    """One finding in one line.

    Attributes:
        key: the finding's key (``B1``).
        label: the paper's claim in a few words.
        verdict: the finding's verdict (:data:`gaitopt.report.findings.VERDICTS`).
        kind: ``shift`` (a comparison with values), ``best`` (a best individual
            against the paper's figure) or ``none`` (nothing to show yet).
        estimate: ``shift``: the Hodges-Lehmann shift A - B of the episode values;
            ``best``: our best individual's mean minus the paper's figure (fitness).
        low, high: ``shift``: the exact :data:`LEVEL` interval of the shift (fitness);
            NaN otherwise, or where the episodes are too few for one.
        p_holm: ``shift``: the Holm-adjusted p of the episode-level U test; NaN otherwise.
        ours: ``best``: our best individual's mean; NaN otherwise.
        paper: ``best``: the paper's figure; NaN otherwise.
    """

    key: str
    label: str
    verdict: str
    kind: Kind
    estimate: float = math.nan
    low: float = math.nan
    high: float = math.nan
    p_holm: float = math.nan
    ours: float = math.nan
    paper: float = math.nan


def glance(result: Result, level: float = LEVEL) -> Glance:
    """The one-line view of ``result``."""
    f = result.finding
    head = (f.key, f.label, result.verdict)
    if not f.is_comparison:
        if result.a.best_mean is None:
            return Glance(*head, "none")
        best = result.a.best_mean
        return Glance(*head, "best", estimate=best - f.value, ours=best, paper=f.value)
    a, b = result.a.episode_medians, result.b.episode_medians if result.b else ()
    if result.episodes is None or len(a) < 2 or len(b) < 2:
        return Glance(*head, "none")
    shift, low, high = equiv.shift_interval(a, b, alpha=(1.0 - level) / 2.0)
    if not (math.isfinite(low) and math.isfinite(high)):
        low = high = math.nan
    return Glance(*head, "shift", shift, low, high, result.episodes.p_holm)


def rows(results: Sequence[Result], level: float = LEVEL) -> list[Glance]:
    """:func:`glance` of every result, in their order."""
    return [glance(r, level) for r in results]


def ours(g: Glance, with_p: bool = False) -> str:
    """What we measured, in a few words (the table's cell), to 0.01 in fitness (0.5 cm/s):
    the shift with its interval (``with_p``: and the Holm-adjusted p), or the best
    individual with the paper's figure."""
    if g.kind == "best":
        return f"best {g.ours:.2f} (paper {g.paper:.2f})"
    if g.kind == "none":
        return "–"
    interval = "" if math.isnan(g.low) else f" [{g.low:+.2f}, {g.high:+.2f}]"
    p = f", p {format_p(g.p_holm)}" if with_p else ""
    return f"{g.estimate:+.2f}{interval}{p}"


def markdown_table(glances: Sequence[Glance]) -> str:
    """The short verdict table: finding, the paper's claim, ours (the shift A - B with
    its interval), verdict (markdown). Short enough for one line a row on a laptop; the
    p values are in the findings' own tables."""
    lines = ["| | the paper says | ours: A - B | verdict |", "|---|---|---|---|"]
    lines += [f"| {g.key} | {g.label} | {ours(g)} | {g.verdict} |" for g in glances]
    return "\n".join(lines)


COLOURS = {
    "reproduced": "#2e7d32",
    "not reproduced": "#e08a00",
    UNDECIDED: "#1f5fb4",
    "contradicted": "#c62828",
    "no verdict yet": "#9e9e9e",
}
"""The colour of each verdict in :func:`draw`."""

CM_S_PER_FITNESS = V_MAX_MPS * 100.0
"""cm/s of average walking speed per unit of fitness (f = 1 + v / v_max for a walk)."""


def draw(glances: Sequence[Glance], path: Path | str, margin: float = equiv.MARGIN_FITNESS) -> Path:
    """The picture: a row per finding, its shift (or best individual minus the paper's
    figure) as a dot coloured by verdict, its interval as a bar, the equivalence margin
    ±``margin`` shaded; a second axis in cm/s of walking speed. Saves a PNG at ``path``."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    path = Path(path)
    fig = Figure(figsize=(9.0, 0.3 * len(glances) + 2.4), dpi=110, layout="constrained")
    ax = fig.add_subplot()
    ax.axvspan(-margin, margin, color="#e8e8e8", zorder=0)
    ax.axvline(0.0, color="#555555", linewidth=0.8, zorder=1)
    shown = [g for g in glances if g.kind != "none"]
    for y, g in enumerate(glances):
        if g.kind == "none":
            continue
        colour = COLOURS.get(g.verdict, "#000000")
        if g.kind == "shift" and not math.isnan(g.low):
            ax.plot([g.low, g.high], [y, y], color=colour, linewidth=2.2, zorder=2)
        marker = "o" if g.kind == "shift" else "D"
        face = colour if g.kind == "shift" else "white"
        ax.plot(g.estimate, y, marker, color=colour, markerfacecolor=face, markersize=7, zorder=3)
    ax.set_yticks(range(len(glances)), [f"{g.key}  {g.label}" for g in glances])
    ax.set_ylim(len(glances) - 0.5, -0.5)
    ax.set_xlabel(
        "A - B in fitness: the shift of the episode values, with its 95 % interval\n"
        "(diamonds: our best individual minus the paper's figure)"
    )
    ax.grid(axis="x", color="#dddddd", linewidth=0.6)
    ax.set_axisbelow(True)
    top = ax.secondary_xaxis(
        "top", functions=(lambda x: x * CM_S_PER_FITNESS, lambda v: v / CM_S_PER_FITNESS)
    )
    top.set_xlabel("the same in cm/s of average walking speed")
    verdicts = [v for v in COLOURS if any(g.verdict == v for g in shown)]
    handles = [
        Line2D([], [], color=COLOURS[v], marker="o", linewidth=2.2, label=v) for v in verdicts
    ]
    handles.append(
        Line2D(
            [],
            [],
            color="#e8e8e8",
            linewidth=8,
            label=f"within ±{margin:g} ({margin * CM_S_PER_FITNESS:g} cm/s)",
        )
    )
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=8)
    ax.set_title("The paper's findings on gaitopt's simulated robot", fontsize=11)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=2 * 110)
    return path
