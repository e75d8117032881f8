"""The tables the experiment commands print: an experiment's summary, the
re-evaluations of ``gaitopt reevaluate``, an episode's recommended parameters.

Each takes the stored results and returns plain text in columns
(:func:`gaitopt.experiments.status.format_table`), with the note that explains it.
"""

from __future__ import annotations

from collections.abc import Sequence

from gaitopt.experiments import reevaluate, status
from gaitopt.experiments.protocol import Summary
from gaitopt.params import PARAMETER_BY_NAME, GaitParams

SUMMARY_NOTE = (
    "n, median, q1, q3, notch: the E*K*R re-evaluations; best trial: the best single "
    "search trial (as in the progress line and gaitopt status); best ind. mean: the best "
    "individual's mean over its re-evaluations"
)


def summary_table(rows: list[tuple[str, Summary | None, float | None, float | None]]) -> str:
    """Per run: median, quartiles and notch interval of the re-evaluations (notch: median
    +- 1.57 IQR / sqrt n), the best single search trial and the best individual's mean.

    ``rows``: (run, summary, best search trial's fitness, best individual's mean).
    """
    header = (
        "configuration",
        "n",
        "median",
        "q1",
        "q3",
        "notch low",
        "notch high",
        "best trial",
        "best ind. mean",
    )
    table: list[tuple[str, ...]] = [header]
    for run, s, best_trial, best_mean in rows:
        trial_text = "-" if best_trial is None else f"{best_trial:.3f}"
        if s is None:
            table.append((run, "0", *["-"] * 5, trial_text, "-"))
            continue
        mean_text = "-" if best_mean is None else f"{best_mean:.3f}"
        table.append(
            (
                run,
                str(s.n),
                *(f"{v:.3f}" for v in (s.median, s.q1, s.q3, s.notch_low, s.notch_high)),
                trial_text,
                mean_text,
            )
        )
    return status.format_table(table)


REEVALUATION_NOTE = (
    "recommended: the optimiser's recommendation after n trials, re-evaluated R times per "
    "episode; top-k: the K best by mean fitness of the first n trials, R times each (at "
    "the budget: the protocol's own); own: the method's own output after n trials (PGRL "
    "its policy, PSO its global best; the others' is their recommendation); common: the "
    "vector of highest shrunken mean among the first n trials, the same rule for every "
    "method; median and mean of the values, falls among them (the mean counts every "
    "fall: what a gait does when walked again)"
)


def reevaluation_table(rows: Sequence[reevaluate.Row]) -> str:
    """Per run, kind and n: episodes, values, median and quartiles of the re-evaluations."""
    table: list[tuple[str, ...]] = [
        ("run", "kind", "n", "episodes", "values", "median", "q1", "q3", "mean", "falls")
    ]
    for r in rows:
        s = r.summary
        numbers = ["-"] * 3 if s is None else [f"{v:.3f}" for v in (s.median, s.q1, s.q3)]
        table.append(
            (r.run, r.kind, str(r.at_trials), str(r.episodes), str(0 if s is None else s.n))
            + tuple(numbers)
            + ("-" if r.mean is None else f"{r.mean:.3f}", str(r.falls))
        )
    return status.format_table(table)


def params_table(params: dict[str, float], searched: tuple[str, ...], start: GaitParams) -> str:
    """Per parameter: its recommended value, unit, value at the start and whether it
    was searched (``gaitopt optimize``'s last table)."""
    table: list[tuple[str, ...]] = [("parameter", "value", "unit", "start", "searched")]
    for name, value in params.items():
        p = PARAMETER_BY_NAME[name]
        mark = "yes" if name in searched else ""
        table.append((name, f"{value:.4f}", p.unit, f"{getattr(start, name):.4f}", mark))
    return status.format_table(table)
