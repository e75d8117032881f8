"""What 200 trials from the hand-tuned gait hand a team: one box per run over its episodes.

The groups ``fair``, ``successor``, ``successor-ablation``, ``successor-first-step``,
``successor-mirrored``, ``confirm-mirrored``, ``successor-lookahead``,
``confirm-lookahead``, ``successor-wide`` and ``successor-short-race`` all ran under
one condition (P1, Fig. 2's trial, the hand-tuned gait as the start, 200 trials) and
were tested on one
statistic: per episode, the mean of the R re-evaluations of the gait the method
recommends after 200 trials (``gaitopt reevaluate``). The report's box plots
(:mod:`gaitopt.report.box_figure`) show the paper's statistic instead (every
re-evaluation of the K best of each episode); this figure shows the tested one, every
episode a dot, so that the page's tables can be read against a picture of the values
they test.

What is drawn is decided by :func:`layout` (no matplotlib), which the tests read.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gaitopt.report.figures import _figure, _save, notch_fits, title_lines
from gaitopt.report.labels import label_for
from gaitopt.report.team import RECOMMENDED, TeamEntry

AT_TRIALS = 200
"""The budget every run of the figure was told, and the reading's."""

RUNS: tuple[str, ...] = (
    "fair-random",
    "fair-pso1",
    "fair-pso2",
    "fair-pgrl",
    "fair-pgrl1",
    "fair-pgrl2",
    "fair-race-cma",
    "first-step-only",
    "ablation-no-first-step",
    "ablation-no-mean-rate",
    "ablation-no-radial",
    "successor-race-cma2",
    "confirm-race-cma2-200",
    "successor-race-cma3",
    "confirm-race-cma3-200",
    "lookahead-race-cma4",
    "confirm-lookahead-race-cma2-200",
    "confirm-race-cma4-200",
    "wide-race-cma5",
    "short-race-cma7",
)
"""The runs drawn, in this order (the paper's methods, then race-cma and its
successors), where the store holds them."""

OWN_COLOUR = "#7fa7d8"
PAPER_COLOUR = "#bbbbbb"
"""gaitopt's own method (any preset or setting of race-cma) and the paper's methods."""

TITLE = (
    "200 trials from the hand-tuned gait: per episode, the mean of the re-evaluations of "
    "the gait each run recommends"
)


@dataclass(frozen=True)
class Column:
    """One run's box.

    Attributes:
        run: the configuration's name; label: its name on the axis.
        values: shape (E,), one per episode.
        falls, reevals: re-evaluations that fell, of all its episodes'.
        notched: whether the notch fits inside the box (:func:`notch_fits`).
        colour: :data:`OWN_COLOUR` or :data:`PAPER_COLOUR`.
    """

    run: str
    label: str
    values: np.ndarray
    falls: int
    reevals: int
    notched: bool
    colour: str


def layout(entries: Sequence[TeamEntry], runs: Sequence[str] = RUNS) -> tuple[Column, ...]:
    """One :class:`Column` per run of ``runs`` that ``entries`` hold (its recommendation
    read at :data:`AT_TRIALS`), in the order of ``runs``."""
    by_run = {
        e.run: e for e in entries if e.kind == RECOMMENDED and e.at_trials == AT_TRIALS and e.values
    }
    columns = []
    for run in runs:
        e = by_run.get(run)
        if e is None:
            continue
        values = np.asarray(e.values, dtype=float)
        columns.append(
            Column(
                run=run,
                label=label_for(run),
                values=values,
                falls=e.falls,
                reevals=e.reevals,
                notched=notch_fits(values),
                colour=OWN_COLOUR if e.method == "race-cma" else PAPER_COLOUR,
            )
        )
    return tuple(columns)


def draw(entries: Sequence[TeamEntry], path: Path | str, runs: Sequence[str] = RUNS) -> Path:
    """The figure of :func:`layout`'s columns into ``path`` (PNG); every episode a dot
    over its run's box (notched where the notch fits), its episodes and falls under it.
    ValueError where ``entries`` hold none of ``runs``."""
    columns = layout(entries, runs)
    if not columns:
        raise ValueError("no run of the figure has re-evaluated recommendations at 200 trials")
    width_in = max(6.0, 1.2 + 0.8 * len(columns))
    fig = _figure(width_in, 4.6)
    ax = fig.add_subplot()
    rng = np.random.default_rng(0)  # fixed jitter: the same picture every time
    for i, c in enumerate(columns, start=1):
        drawn = ax.boxplot(
            [c.values],
            positions=[i],
            notch=c.notched,
            widths=0.55,
            patch_artist=True,
            showfliers=False,
            medianprops={"color": "black", "linewidth": 1.5, "zorder": 2},
        )
        drawn["boxes"][0].set_facecolor(c.colour)
        drawn["boxes"][0].set_alpha(0.75)
        ax.scatter(
            i + rng.uniform(-0.15, 0.15, c.values.size),
            c.values,
            s=12,
            c="#333333",
            edgecolors="white",
            linewidths=0.4,
            alpha=0.8,
            zorder=3,
        )
    ticks = [
        f"{textwrap.fill(c.label, 13)}\n{c.values.size} ep.\nfalls {c.falls}/{c.reevals}"
        for c in columns
    ]
    ax.set_xticks(range(1, len(columns) + 1), ticks, fontsize=6.5)
    ax.set_xlim(0.4, len(columns) + 0.6)
    ax.set_ylabel("mean fitness of the R re-evaluations")
    ax.grid(axis="y", alpha=0.3)
    ax.set_title(title_lines(TITLE, width_in - 0.8), fontsize=9)
    return _save(fig, path)
