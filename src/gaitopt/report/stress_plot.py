"""The plot of ``gaitopt stress --plot``: falls and speed per condition, gaits side by side.

Left: each gait's fall rate per condition with Wilson's 95 % interval. Right: median
average speed against fall rate, one marker per (gait, condition): a gait that carries
over sits top left (fast, no falls) in every condition. matplotlib is imported here only.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from gaitopt.outputs import atomic_write
from gaitopt.stress.conditions import Condition
from gaitopt.stress.walks import Cell

COLOURS = (
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
    "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173",
)  # fmt: skip
"""Fifteen distinguishable colours, one per gait (cycled beyond)."""


def draw(cells: Sequence[Cell], conditions: Sequence[Condition], path: Path | str) -> None:
    """Write the figure to ``path`` (.png, .svg or .pdf), whole or not at all."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gaits = list(dict.fromkeys(c.gait for c in cells))
    names = [c.name for c in conditions]
    by = {(c.condition, c.gait): c for c in cells}
    fig, (left, right) = plt.subplots(
        1, 2, figsize=(12, 0.45 * len(names) + 2.5), gridspec_kw={"width_ratios": [3, 2]}
    )
    height = 0.8 / max(1, len(gaits))
    for g, gait in enumerate(gaits):
        colour = COLOURS[g % len(COLOURS)]
        ys, rates, lows, highs, speeds = [], [], [], [], []
        for i, name in enumerate(names):
            cell = by[(name, gait)]
            low, high = cell.falls_interval
            rate = cell.falls / cell.n
            ys.append(i + (g - (len(gaits) - 1) / 2) * height)
            rates.append(100 * rate)
            lows.append(100 * (rate - low))
            highs.append(100 * (high - rate))
            speeds.append(100 * cell.median_speed_mps)
        left.errorbar(rates, ys, xerr=[lows, highs], fmt="o", color=colour, label=gait,
                      capsize=2, markersize=4)  # fmt: skip
        right.scatter(rates, speeds, color=colour, s=18)
    left.set_yticks(range(len(names)), names)
    left.invert_yaxis()
    left.set_xlim(-2, 102)
    left.set_xlabel("walks that fell (%), with Wilson's 95 % interval")
    left.grid(axis="x", alpha=0.3)
    right.set_xlabel("walks that fell (%)")
    right.set_ylabel("median average speed (cm/s)")
    right.set_xlim(-2, 102)
    right.grid(alpha=0.3)
    n = cells[0].n if cells else 0
    fig.suptitle(f"stress test: {len(gaits)} gaits, {len(names)} conditions, {n} walks each")
    left.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    path = Path(path)
    with atomic_write(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
