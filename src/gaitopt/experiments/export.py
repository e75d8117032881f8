"""Export of every stored trial to CSV or Parquet, for users' own analysis.

One row per trial: where it sits (run, phase, episode, trial index or individual
and repetition), its seed, its outcome, its timing, the normalised vector ``x``
(a JSON list: runs differ in dimension) and one column per gait parameter in
physical units (empty for synthetic problems). Runs with parameters of their own
(``[[configuration.parameter]]``) add a column per declared name after Table I's,
in the order first met; other runs leave those empty.

The extra re-evaluations of ``gaitopt reevaluate`` follow the trials, one row each, with
phase ``extra-reeval`` and five columns of their own (``kind``, ``at_trials``,
``rank``, ``chosen_mean``, ``chosen_samples``), empty in the other rows; their
``trial_index`` and ``individual`` are empty.

``episode``, ``trial_index``, ``individual``, ``repetition`` and ``rank`` count from 1,
as everything gaitopt shows (``gaitopt.numbering``); the database keeps them from 0.
"""

from __future__ import annotations

import csv
import itertools
import json
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from gaitopt.columns import EXTRA_COLUMNS, FLAG_COLUMNS
from gaitopt.experiments.store import Store
from gaitopt.numbering import shown
from gaitopt.outputs import atomic_write
from gaitopt.params import TABLE_I

FORMATS = ("csv", "parquet")

EXTRA_PHASE = "extra-reeval"
"""The ``phase`` of an extra re-evaluation (``gaitopt reevaluate``) in an export."""

_NUMBERED = ("episode", "trial_index", "individual", "repetition", "rank")
"""Stored from 0, exported from 1."""
_INT = (*_NUMBERED, "seed", "at_trials", "chosen_samples")
_BOOL = FLAG_COLUMNS
_STR = ("run", "phase", "x", "reason", "worker", "finished_utc", "kind")


class ExportError(RuntimeError):
    """The export cannot be written (e.g. Parquet without pyarrow)."""


def _trials(store: Store, runs: Sequence[str] | None) -> Iterator[dict[str, Any]]:
    if runs is None:
        yield from store.iter_trials()
        return
    for run in sorted(runs):  # iter_trials orders by run too
        yield from store.iter_trials(run)


def _extra_reevals(store: Store, runs: Sequence[str] | None) -> Iterator[dict[str, Any]]:
    """The extra re-evaluations as rows of the trials' shape (phase ``extra-reeval``)."""
    chosen = sorted(runs) if runs is not None else [None]
    for run in chosen:
        for row in store.iter_extra_reevals(run):
            extra = {c: row.pop(c) for c in EXTRA_COLUMNS}
            trial = {"run": row.pop("run"), "phase": EXTRA_PHASE, "episode": row.pop("episode")}
            trial |= {"trial_index": None, "individual": None}
            yield trial | row | extra


def rows(store: Store, runs: Sequence[str] | None = None) -> tuple[list[str], list[dict[str, Any]]]:
    """Column names and rows of the trials of ``runs`` (default: all), then of their
    extra re-evaluations."""
    out = []
    names = {p.name: None for p in TABLE_I}  # an ordered set: Table I, then the others
    for trial in itertools.chain(_trials(store, runs), _extra_reevals(store, runs)):
        raw = trial.pop("params")
        params = json.loads(raw) if raw else {}
        names.update(dict.fromkeys(params))
        trial["params"] = params
        for key in _BOOL:
            if trial[key] is not None:
                trial[key] = bool(trial[key])
        for key in _NUMBERED:
            if trial.get(key) is not None:
                trial[key] = shown(trial[key])
        out.append(trial)
    for trial in out:
        params = trial.pop("params")
        for column in EXTRA_COLUMNS:
            trial.setdefault(column, None)
        trial.update({name: params.get(name) for name in names})
    columns = list(out[0]) if out else []
    return columns, out


def export(store: Store, out: Path | str, fmt: str, runs: Sequence[str] | None = None) -> int:
    """Write the trials of ``runs`` (default: all) to ``out`` as ``fmt`` (csv or parquet).

    Returns the row count. The file appears whole or not at all (written beside it,
    then renamed); its folder must exist.
    """
    if fmt not in FORMATS:
        raise ExportError(f"unknown format {fmt!r}; known: {', '.join(FORMATS)}")
    out = Path(out)
    columns, data = rows(store, runs)
    if fmt == "parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise ExportError(
                "Parquet export needs pyarrow: pip install 'gaitopt[parquet]'"
            ) from None

        def kind(name: str) -> pa.DataType:
            if name in _INT:
                return pa.int64()
            if name in _BOOL:
                return pa.bool_()
            return pa.string() if name in _STR else pa.float64()

        schema = pa.schema([(c, kind(c)) for c in columns])
        table = pa.Table.from_pylist(data, schema=schema)
        with atomic_write(out) as tmp:
            pq.write_table(table, tmp)
        return len(data)
    with atomic_write(out) as tmp, tmp.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        writer.writerows(data)
    return len(data)
