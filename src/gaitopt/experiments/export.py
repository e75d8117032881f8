"""Export of every stored trial to CSV or Parquet, for users' own analysis.

One row per trial: where it sits (run, phase, episode, trial index or individual
and repetition), its seed, its outcome, its timing, the normalised vector ``x``
(a JSON list: runs differ in dimension) and one column per gait parameter in
physical units (empty for synthetic problems). Runs with parameters of their own
(``[[configuration.parameter]]``) add a column per declared name after Table I's,
in the order first met; other runs leave those empty.

``episode``, ``trial_index``, ``individual`` and ``repetition`` count from 1, as
everything gaitopt shows (``gaitopt.numbering``); the database keeps them from 0.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from gaitopt.experiments.store import Store
from gaitopt.numbering import shown
from gaitopt.outputs import atomic_write
from gaitopt.params import PARAMETERS

FORMATS = ("csv", "parquet")

_NUMBERED = ("episode", "trial_index", "individual", "repetition")
"""Stored from 0, exported from 1."""
_INT = (*_NUMBERED, "seed")
_BOOL = ("fell", "reached")
_STR = ("run", "phase", "x", "reason", "worker", "finished_utc")


class ExportError(RuntimeError):
    """The export cannot be written (e.g. Parquet without pyarrow)."""


def _trials(store: Store, runs: Sequence[str] | None) -> Iterator[dict[str, Any]]:
    if runs is None:
        yield from store.iter_trials()
        return
    for run in sorted(runs):  # iter_trials orders by run too
        yield from store.iter_trials(run)


def rows(store: Store, runs: Sequence[str] | None = None) -> tuple[list[str], list[dict[str, Any]]]:
    """Column names and rows of the trials of ``runs`` (default: all)."""
    out = []
    names = {p.name: None for p in PARAMETERS}  # an ordered set: Table I, then declared
    for trial in _trials(store, runs):
        raw = trial.pop("params")
        params = json.loads(raw) if raw else {}
        names.update(dict.fromkeys(params))
        trial["params"] = params
        for key in ("fell", "reached"):
            if trial[key] is not None:
                trial[key] = bool(trial[key])
        for key in _NUMBERED:
            if trial[key] is not None:
                trial[key] = shown(trial[key])
        out.append(trial)
    for trial in out:
        params = trial.pop("params")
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
