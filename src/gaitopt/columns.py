"""The columns of a stored trial, declared once.

The store's trial tables (``trials`` and ``extra_reevals`` of
:mod:`gaitopt.experiments.schema`) hold a trial's outcome in the columns of
:data:`OUTCOME`, in this order and with these SQL types; the whole outcome is kept
besides as JSON (column ``outcome``), with any field that has no column (``wall_s``,
``message``, what a robot's outcome adds). The store writes and reads these
columns, the archive rebuilds the outcome's JSON from them, the export shows the
flags as booleans, and a declared parameter may take none of an export's column
names (:data:`EXPORT_NAMES`). The columns are part of the store's schema version 1:
an outcome field added later goes into the JSON, not into a new column.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Column:
    """One outcome column.

    Attributes:
        name: the column, and the outcome's key it holds.
        sql: its SQLite type and constraint.
        flag: a yes/no value, stored as 0 or 1 (JSON and the export: a boolean).
    """

    name: str
    sql: str
    flag: bool = False


OUTCOME = (
    Column("fitness", "REAL NOT NULL"),
    Column("distance_m", "REAL"),
    Column("time_s", "REAL"),
    Column("fell", "INTEGER", flag=True),
    Column("reached", "INTEGER", flag=True),
    Column("reason", "TEXT"),
    Column("speed_mps", "REAL"),
    Column("top_speed_mps", "REAL"),
)
"""A trial's outcome in the trial tables, in their order."""

OUTCOME_COLUMNS = tuple(c.name for c in OUTCOME)
FLAG_COLUMNS = tuple(c.name for c in OUTCOME if c.flag)
"""The outcome columns that hold a yes/no value."""

PLACE_COLUMNS = ("run", "phase", "episode", "trial_index", "individual", "repetition")
"""Where a trial stands in its run (an export's first columns)."""

RECORD_COLUMNS = ("duration_s", "worker", "finished_utc")
"""How a trial was run: its wall time (s), the worker, when it finished (UTC)."""

EXTRA_COLUMNS = ("kind", "at_trials", "rank", "chosen_mean", "chosen_samples")
"""The columns only extra re-evaluations (``gaitopt reevaluate``) fill in an export."""

EXPORT_NAMES = frozenset(
    (*PLACE_COLUMNS, "x", "seed", *OUTCOME_COLUMNS, *RECORD_COLUMNS, *EXTRA_COLUMNS)
)
"""Every column of ``gaitopt export`` besides the parameters' own."""


def outcome_sql(indent: str = "    ") -> str:
    """The outcome columns' lines of a ``CREATE TABLE``: ``fitness REAL NOT NULL,`` and
    so on, one a line, each ending in a comma and a newline."""
    return "".join(f"{indent}{c.name} {c.sql},\n" for c in OUTCOME)


def stored_values(outcome: Mapping[str, Any]) -> list[Any]:
    """The outcome's values as the store writes them into the outcome columns, in their
    order: the fitness as a float, the flags as 0 or 1, a missing key as None.

    Raises:
        KeyError: the outcome has no fitness.
    """
    values = []
    for c in OUTCOME:
        value = outcome.get(c.name)
        if c.name == "fitness":
            value = float(outcome["fitness"])
        elif c.flag and value is not None:
            value = int(bool(value))
        values.append(value)
    return values
