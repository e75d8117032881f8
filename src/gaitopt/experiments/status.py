"""Where the runs of a store stand (``gaitopt status``, and the tables of export and
import): each run's stored and planned trials and its state, the pace of a running
store and what is left, as one aligned text table.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from gaitopt.definition.trial import changes as trial_changes
from gaitopt.experiments import config as cfg
from gaitopt.experiments.progress import format_duration
from gaitopt.experiments.records import RunInfo


def status_row(info: RunInfo, holder: int | None = None) -> dict[str, Any]:
    """One run of ``gaitopt status``: stored and planned trials, and its state.

    A real-robot run (``gaitopt robot``) plans no re-evaluations: ``reeval_planned``,
    ``top_k`` and ``reevals`` are None and it is finished when its search is. So does a
    run that ``gaitopt optimize`` made (``search_only``, until ``gaitopt experiment``
    plays its protocol). A reference (the hand-tuned gait, ``reference`` True) has no
    search and no episodes: its E*K*R re-evaluations are all it plans.
    ``holder``: the pid of the process that holds the database's run lock
    (``Store.lock_holder``); an unfinished run with trials stored is then "running
    (pid N)", one without any "waiting (pid N runs the database)": that process may
    be running it (the lock is the database's, one process runs at a time).
    """
    ident = info.identity
    budget, top_k, reevals = (
        ident["budget_trials"],
        ident["protocol"]["top_k"],
        ident["protocol"]["reevals"],
    )
    reference = ident["optimizer"]["method"] == cfg.REFERENCE_METHOD
    robot = cfg.LAB_KEY in ident
    no_reevals = robot or (info.search_only and info.reeval_trials == 0)
    planned_search = 0 if reference else info.episodes_planned * budget
    planned_reeval = None if no_reevals else info.episodes_planned * top_k * reevals
    search_done = info.search_trials >= planned_search
    pid = None if holder is None else (holder if holder > 0 else "?")
    if search_done and (planned_reeval is None or info.reeval_trials >= planned_reeval):
        state = "finished"
    elif holder is not None and info.search_trials + info.reeval_trials == 0:
        state = f"waiting (pid {pid} runs the database)"
    elif holder is not None:
        state = f"running (pid {pid})"
    elif robot:
        state = "in progress (gaitopt robot)"
    elif search_done and info.reeval_trials == 0:
        state = "search done, no re-evaluations yet"
    else:
        state = "would resume"
    return {
        "run": info.name,
        "configuration": info.configuration,
        "source": info.source,
        "episodes_planned": info.episodes_planned,
        "episodes_done": info.episodes_done,
        "search_trials": info.search_trials,
        "search_planned": planned_search,
        "reeval_trials": info.reeval_trials,
        "reeval_planned": planned_reeval,
        "top_k": None if no_reevals else top_k,
        "reevals": None if no_reevals else reevals,
        "best_search_fitness": info.best_search_fitness,
        "state": state,
        "extra_reevals": info.extra_reevals,
        "reference": reference,
        "trial": ident.get("trial"),
        "trial_changes": [] if ident.get("problem") is not None else _changes(ident),
    }


def _changes(ident: dict[str, Any]) -> list[str]:
    """The run's trial where it is not the paper's simulated trial, in words."""
    trial = ident.get("trial")
    return trial_changes(trial) if isinstance(trial, dict) else []


RATE_WINDOW_S = 600.0
"""``gaitopt status`` reads a running store's rate off the trials stored in this many
seconds before its newest (a pause longer than this, a stop and resume, is left out)."""


def trials_left(row: dict[str, Any]) -> int:
    """The search trials and re-evaluations a ``gaitopt status`` row still plans."""
    search = max(0, row["search_planned"] - row["search_trials"])
    planned = row["reeval_planned"]
    return search + (0 if planned is None else max(0, planned - row["reeval_trials"]))


def running_pace(rows: list[dict[str, Any]], times: Sequence[float]) -> dict[str, Any] | None:
    """The rate of a running store and what is left, or None where nothing runs.

    ``rows``: :func:`status_row`'s; ``times``: when the latest trials were stored (UTC
    epoch seconds, newest first: ``Store.recent_trial_times``). Returns the rate
    (trials/s over the span of ``times``), how many trials it is read from, the newest
    one's time, the trials left in every run not finished and the seconds they take at
    that rate (None where nothing is left).
    """
    if not any(r["state"].startswith(("running", "waiting")) for r in rows):
        return None
    if len(times) < 2 or times[0] <= times[-1]:
        return None
    rate = (len(times) - 1) / (times[0] - times[-1])
    left = sum(trials_left(r) for r in rows if r["state"] != "finished")
    return {
        "trials_per_s": rate,
        "from_trials": len(times),
        "newest_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(times[0])),
        "trials_left": left,
        "seconds_left": left / rate if left else None,
    }


def pace_line(pace: dict[str, Any]) -> str:
    """:func:`running_pace` in words, one line."""
    head = (
        f"pace: {pace['trials_per_s']:.1f} trials/s over the last {pace['from_trials']} "
        f"trials stored (the newest at {pace['newest_utc'][11:19]} UTC)"
    )
    if pace["seconds_left"] is None:
        return head
    return (
        f"{head}; {pace['trials_left']} trials left in the runs not finished: "
        f"about {format_duration(pace['seconds_left'])} at that rate"
    )


def status_table(rows: list[dict[str, Any]], extra: dict[str, str] | None = None) -> str:
    """The table of ``gaitopt status`` (also printed by export and import).

    ``extra``: a last column ``import`` by run name (what ``gaitopt import`` did).
    """
    header = ("run", "episodes", "search trials", "re-evaluations", "K", "R", "best trial")
    table = [(*header, "state", *(("import",) if extra else ()))]
    for r in rows:
        best = "-" if r["best_search_fitness"] is None else f"{r['best_search_fitness']:.3f}"
        reevals = (
            "-" if r["reeval_planned"] is None else f"{r['reeval_trials']}/{r['reeval_planned']}"
        )
        table.append(
            (
                r["run"],
                "-" if r.get("reference") else f"{r['episodes_done']}/{r['episodes_planned']}",
                f"{r['search_trials']}/{r['search_planned']}",
                reevals,
                "-" if r["top_k"] is None else str(r["top_k"]),
                "-" if r["reevals"] is None else str(r["reevals"]),
                best,
                r["state"],
                *((extra.get(r["run"], ""),) if extra else ()),
            )
        )
    return format_table(table)


def format_table(rows: list[tuple[str, ...]]) -> str:
    """Rows of cells as aligned text: the first column left, the others right, a rule
    under the header (the first row)."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = []
    for j, r in enumerate(rows):
        cells = [
            c.ljust(w) if i == 0 else c.rjust(w)
            for i, (c, w) in enumerate(zip(r, widths, strict=True))
        ]
        lines.append("  ".join(cells).rstrip())
        if j == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)
