"""The outcome columns, declared once, are the store's columns and its stored values."""

from __future__ import annotations

import pytest

from gaitopt import columns
from gaitopt.experiments.opening import open_store


def test_the_trial_tables_hold_the_outcome_columns_in_order(tmp_path):
    with open_store(tmp_path / "s.sqlite") as store:
        store.ensure_extra_reevals()
        for table in ("trials", "extra_reevals"):
            info = store.connection.execute(f"PRAGMA table_info({table})").fetchall()
            names = [row[1] for row in info]
            first = names.index("fitness")
            held = info[first : first + len(columns.OUTCOME)]
            assert [(r[1], r[2], bool(r[3])) for r in held] == [
                (c.name, c.sql.split()[0], c.sql.endswith("NOT NULL")) for c in columns.OUTCOME
            ]
            assert names[first + len(columns.OUTCOME)] == "outcome"
            assert set(names) - {"params", "outcome"} <= columns.EXPORT_NAMES


def test_stored_values_are_what_the_columns_hold():
    outcome = {"fitness": 1, "distance_m": 4.5, "fell": False, "reached": 1.0, "wall_s": 2.0}
    values = dict(zip(columns.OUTCOME_COLUMNS, columns.stored_values(outcome), strict=True))
    assert values == {
        "fitness": 1.0,
        "distance_m": 4.5,
        "time_s": None,
        "fell": 0,
        "reached": 1,
        "reason": None,
        "speed_mps": None,
        "top_speed_mps": None,
    }
    assert type(values["fitness"]) is float and type(values["reached"]) is int
    assert columns.FLAG_COLUMNS == ("fell", "reached")
    with pytest.raises(KeyError):
        columns.stored_values({"distance_m": 1.0})
