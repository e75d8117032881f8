"""Fig. 5 of a robot run for ``gaitopt robot status``: the report's figure.

The drawing is :func:`gaitopt.report.figures.evolution_plot`, the figure of
``gaitopt report``; this module only says clearly when matplotlib (the ``[plot]``
extra) is missing. The lab's command draws it; the lab itself draws nothing.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from gaitopt.experiments.store import Store


class PlotUnavailable(ImportError):
    """matplotlib is not installed (``pip install 'gaitopt[plot]'``)."""


def plot_run(store: Store, run: str, path: Path | str) -> Path:
    """Write Fig. 5 of ``run``, its counted trials' fitness in order, as a PNG at ``path``.

    Trials are numbered from 1, as ``gaitopt robot`` numbers them. Discarded trials
    are not stored as trials, so they are not drawn (as in Fig. 5).

    Raises:
        PlotUnavailable: matplotlib is not installed.
    """
    try:
        importlib.import_module("matplotlib.figure")
    except ImportError as exc:
        raise PlotUnavailable(
            f"no plot: matplotlib is not installed ({exc}); pip install 'gaitopt[plot]'"
        ) from None
    from gaitopt.report import data, figures

    return figures.evolution_plot(data.load_run(store, run), path, first_trial=1)
