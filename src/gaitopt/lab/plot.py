"""Fig. 5: the fitness of every trial of a run, in order (matplotlib imported here only)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

RUNNING_MEAN_TRIALS = 25
"""Width of the running mean drawn over the trials."""


class PlotUnavailable(ImportError):
    """matplotlib is not installed (``pip install 'gaitopt[plot]'``)."""


def plot_fitness(fitness: Sequence[float], path: Path | str, *, title: str) -> Path:
    """Write a PNG of fitness over trial number, with a running mean.

    Args:
        fitness: every counted trial's fitness in order, shape (n,) (discarded
            trials are not in it, as in Fig. 5).
        path: the PNG to write.
        title: the plot's title.
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise PlotUnavailable(
            f"no plot: matplotlib is not installed ({exc}); pip install 'gaitopt[plot]'"
        ) from None
    values = np.asarray(fitness, dtype=float)
    trials = np.arange(1, values.size + 1)
    fig = Figure(figsize=(7.0, 3.5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.scatter(trials, values, s=8, color="tab:blue", label="trial")
    if values.size >= RUNNING_MEAN_TRIALS:
        kernel = np.ones(RUNNING_MEAN_TRIALS) / RUNNING_MEAN_TRIALS
        mean = np.convolve(values, kernel, mode="valid")
        ax.plot(trials[RUNNING_MEAN_TRIALS - 1 :], mean, color="tab:red", label="running mean")
    ax.axhline(1.0, color="0.6", linewidth=0.8, linestyle="--")
    ax.set_xlabel("trial")
    ax.set_ylabel("fitness")
    ax.set_title(title)
    ax.set_xlim(0, max(values.size, 1) + 1)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path
