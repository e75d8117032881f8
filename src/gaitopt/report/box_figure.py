"""The box plots of Fig. 2, Fig. 3 and Sec. VIII-C: one box per configuration over its
E*K*R re-evaluated fitness values.

What is drawn is decided by :func:`box_layout` (no matplotlib), so that the page's
caption and the tests read the same decisions the picture is drawn from:

- where some values reach d_exp (f >= 1) and some do not (the robot's fitness of
  Sec. VI; a synthetic problem's values have no such line), a box spans only its walks
  that reached d_exp and the others (f < 1: a fall, the time limit) are a count
  written under it, so that the y axis shows the differences among the walks instead
  of being stretched down to the falls near 0;
- below ``DOTS_BELOW_N`` values a box shows every value as a dot, coloured by its
  episode (:func:`gaitopt.report.figures.episode_colour`); at more, a cloud of dots
  would hide the median and the notches, and there are none;
- a legend only where it tells boxes apart (two colours or more), an episode key only
  where there are dots of two episodes or more.
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gaitopt.report.data import Experiment, RunData, reeval_episodes
from gaitopt.report.figures import (
    _figure,
    _save,
    axis_label,
    episode_colour,
    notch_fits,
    title_lines,
)
from gaitopt.report.labels import is_reference, shown_number

DOTS_BELOW_N = 200
"""A box shows its values as dots only while it has fewer than this many."""

LEGEND = {
    "#7fa7d8": "phase reset",
    "#f0c27f": "no phase reset",
    "#bbbbbb": "P1 (reference)",
    "#7fbf7f": "P1 with a parameter added",
    "#e8a07f": "P1 with a parameter removed",
}
"""What each box colour means, for the legend."""


@dataclass(frozen=True)
class Box:
    """One configuration's box, as drawn.

    Attributes:
        label: the configuration's label (the paper's name, :mod:`~gaitopt.report.labels`).
        n: its re-evaluations, all of them.
        values: shape (m,), the fitness values the box spans (m <= n): those with
            f >= 1 where the layout counts falls apart, else all n.
        short: how many of the n have f < 1 and are counted under the box instead
            (0 where the layout does not count them apart).
        episodes: shape (m,), the stored episode of each of ``values``.
        dots: whether ``values`` are drawn as dots (n < ``DOTS_BELOW_N``).
        colour: the box's face colour (a key of ``LEGEND``).
        notched: whether its notch lies inside the box (:func:`notch_fits` of ``values``).
        reference: the box the others are read against (P1 in Sec. VIII-C).
    """

    label: str
    n: int
    values: np.ndarray
    short: int
    episodes: np.ndarray
    dots: bool
    colour: str
    notched: bool
    reference: bool


@dataclass(frozen=True)
class BoxLayout:
    """Every box of one experiment, and what the figure says about them.

    Attributes:
        boxes: one per run, in the experiment's order.
        split: whether falls (f < 1) are counted apart from the boxes.
        legend: the box colours the legend names (empty: one colour, no legend).
        episode_key: the stored episodes the dots' key lists, sorted (empty where no
            box has dots of two episodes or more).
    """

    boxes: tuple[Box, ...]
    split: bool
    legend: tuple[str, ...]
    episode_key: tuple[int, ...]


def box_layout(experiment: Experiment) -> BoxLayout:
    """What :func:`box_plot` draws for ``experiment`` (see the module's docstring)."""
    every = [np.asarray(r.reeval_fitness, dtype=float) for r in experiment.runs]
    pooled = np.concatenate(every) if every else np.zeros(0)
    robot = all(r.is_robot for r in experiment.runs if r.reeval_fitness)  # f >= 1: reached
    split = robot and bool(np.any(pooled >= 1.0) and np.any(pooled < 1.0))
    boxes = []
    for run, v in zip(experiment.runs, every, strict=True):
        keep = v >= 1.0 if split else np.ones(v.size, dtype=bool)
        values = v[keep]
        boxes.append(
            Box(
                label=run.label,
                n=int(v.size),
                values=values,
                short=int(v.size - keep.sum()),
                episodes=np.asarray(reeval_episodes(run), dtype=int).reshape(-1)[keep],
                dots=bool(values.size) and v.size < DOTS_BELOW_N,
                colour=box_colour(run),
                notched=notch_fits(values),
                reference=is_reference(run.configuration),
            )
        )
    legend = tuple(dict.fromkeys(b.colour for b in boxes if b.n))
    dotted = sorted({int(e) for b in boxes if b.dots for e in b.episodes})
    return BoxLayout(
        tuple(boxes),
        split,
        legend if len(legend) > 1 else (),
        tuple(dotted) if len(dotted) > 1 else (),
    )


def box_colour(run: RunData) -> str:
    """A box's face colour: grey for the reference, green or orange for a parameter
    added or removed (Sec. VIII-C), else blue or yellow for phase reset on or off."""
    name = run.configuration
    if is_reference(name):
        return "#bbbbbb"
    if name.startswith("P1+"):
        return "#7fbf7f"  # a parameter added
    if name.startswith("P1-"):
        return "#e8a07f"  # a parameter removed
    trial = run.identity.get("trial", {})
    return "#7fa7d8" if trial.get("phase_reset", True) else "#f0c27f"


def box_plot(experiment: Experiment, path: Path | str, *, title: str | None = None) -> Path:
    """Box plots of the re-evaluated fitness, one per run, in the paper's order.

    Drawn from :func:`box_layout`. Boxes are notched where :func:`notch_fits` (the
    tick label says "no notch" otherwise); runs without re-evaluations yet get an
    empty slot labelled "(none yet)". A reference run (P1 in Sec. VIII-C) is drawn
    grey, and its median (and notch, where it fits) run across the plot so that the
    added and removed sets read against it.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    layout = box_layout(experiment)
    boxes = layout.boxes
    width_in = max(5.0, 1.4 + 1.0 * len(boxes))
    fig = _figure(width_in, 4.4)
    ax = fig.add_subplot()
    for notched in (True, False):
        chosen = [i for i, b in enumerate(boxes) if b.values.size and b.notched == notched]
        if not chosen:
            continue
        drawn = ax.boxplot(
            [boxes[i].values for i in chosen],
            positions=[i + 1 for i in chosen],
            notch=notched,
            widths=0.55,
            patch_artist=True,
            showfliers=False,
            medianprops={"color": "black", "linewidth": 1.5, "zorder": 2},
        )
        for patch, i in zip(drawn["boxes"], chosen, strict=True):
            patch.set_facecolor(boxes[i].colour)
            patch.set_alpha(0.75)
    rng = np.random.default_rng(0)  # fixed jitter: the same picture every time
    for i, b in enumerate(boxes):
        if not b.dots:
            continue
        m = b.values.size
        ax.scatter(
            i + 1 + rng.uniform(-0.17, 0.17, m),
            b.values,
            s=22 if m <= 50 else 10,
            c=[episode_colour(int(e)) for e in b.episodes],
            edgecolors="white",
            linewidths=0.5,
            alpha=0.9,
            zorder=3,
        )
    for b in boxes:
        if b.reference and b.values.size:
            q1, median, q3 = np.percentile(b.values, [25, 50, 75])
            if b.notched:
                half = 1.57 * (q3 - q1) / math.sqrt(b.values.size)
                ax.axhspan(median - half, median + half, color="#999999", alpha=0.15, zorder=0)
            ax.axhline(median, color="#666666", linestyle="--", linewidth=1, zorder=0)
    ax.set_xticks(range(1, len(boxes) + 1), [_tick(b) for b in boxes], fontsize=7.5)
    ax.set_xlim(0.4, len(boxes) + 0.6)
    if layout.split:
        _short_counts(ax, boxes)
    else:
        ax.set_ylabel("fitness f(d, v) of the re-evaluations")
    if layout.legend:  # beside the axes, where it covers no box and no dot
        fig.legend(
            handles=[Patch(facecolor=c, alpha=0.75, label=LEGEND[c]) for c in layout.legend],
            fontsize=7,
            loc="outside right lower",
            frameon=False,
        )
    if layout.episode_key:
        handles = [
            Line2D(
                [], [], marker="o", linestyle="", markersize=5, label=str(shown_number(e)),
                markerfacecolor=episode_colour(e), markeredgecolor="white",
            )
            for e in layout.episode_key
        ]  # fmt: skip
        fig.legend(
            handles=handles,
            title="episode",
            fontsize=7,
            title_fontsize=7,
            loc="outside right upper",
            frameon=False,
            handletextpad=0.1,
        )
    ax.grid(axis="y", alpha=0.3)
    ax.set_title(
        title_lines(title or experiment.description or experiment.name, width_in - 0.8),
        fontsize=9,
    )
    return _save(fig, path)


def _tick(b: Box) -> str:
    text = axis_label(b.label)
    if "$" not in text:
        text = textwrap.fill(text, 12)
    if not b.n:
        return text + "\n(none yet)"
    return text + f"\nn = {b.n}" + ("" if b.notched or not b.values.size else "\nno notch")


def _short_counts(ax: object, boxes: tuple[Box, ...]) -> None:
    """Under each box, how many of its values have f < 1; the y axis spans the rest."""
    ax.set_ylabel("fitness of the walks that reached d_exp (f ≥ 1)")  # type: ignore[attr-defined]
    for i, b in enumerate(boxes):
        if b.n:
            ax.text(  # type: ignore[attr-defined]
                i + 1,
                0.015,
                f"falls (f < 1):\n{b.short} ({100.0 * b.short / b.n:.0f} %)",
                transform=ax.get_xaxis_transform(),  # type: ignore[attr-defined]
                ha="center",
                va="bottom",
                fontsize=7,
                color="#b03030",
            )
    drawn = [b.values for b in boxes if b.values.size]
    if drawn:
        low = min(float(v.min()) for v in drawn)
        high = max(float(v.max()) for v in drawn)
        span = max(high - low, 1e-3)
        ax.set_ylim(low - 0.28 * span, high + 0.06 * span)  # type: ignore[attr-defined]
