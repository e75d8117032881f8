"""Archive format version 2's rows: what is left out is rebuilt exactly, or kept verbatim."""

from __future__ import annotations

import json
import lzma
import math
import sqlite3
from pathlib import Path

import pytest

from gaitopt.cli import main
from gaitopt.experiments import archive, archive_rows, seeds
from gaitopt.experiments import config as cfg
from gaitopt.experiments.objectives import make_objective
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.records import TrialRecord
from gaitopt.experiments.schema import REEVAL, SEARCH

ROBOT_TOML = """
[[configuration]]
name = "robot-pgrl2"
optimizer = { method = "pgrl", preset = "pgrl2" }
budget_trials = 10
parameters = { set = "P1" }
trial = { d_exp_m = 0.3 }
protocol = { episodes = 1, top_k = 1, reevals = 2 }
"""

X = (0.25, 0.5, 0.125, 0.75, 0.375, 0.625, 0.875, 0.0625)


def _outcome(seed: int, wall_s: float = 1.234567891, **changes) -> dict:
    """A robot trial's outcome dict, as ``TrialOutcome.as_dict`` gives it."""
    values = {
        "distance_m": 0.30112,
        "fell": False,
        "fitness": 1.0471975511965976,
        "message": "",
        "reached": True,
        "reason": "reached",
        "seed": seed,
        "speed_mps": 0.1234,
        "time_s": 2.4096385542,
        "top_speed_mps": 0.2,
        "wall_s": wall_s,
    }
    values.update(changes)
    return {k: v for k, v in values.items() if v is not ...}


def _robot_store(tmp_path: Path) -> tuple[Path, cfg.Configuration]:
    """A store with a simulated robot's run (trials written as the engine writes them, some
    edited) and a real robot's run (which no configuration rebuilds); no simulation."""
    toml = tmp_path / "robot.toml"
    toml.write_text(ROBOT_TOML)
    config = cfg.load_file(toml).configurations[0]
    physical = make_objective(config).physical
    db = tmp_path / "robot.sqlite"
    with open_store(db) as store:
        store.register_run("sim", config.name, "test", config.identity(), config.identity_hash(), 1)
        lab = {**config.identity(), "lab": {"robot": "ours"}}
        store.register_run("lab", "real-robot", "test", lab, archive.identity_hash(lab), 1)

        def search(run: str, i: int, seed: int | None = None, **fields) -> None:
            seed = seeds.trial_seed(config.seed, config.name, 0, i) if seed is None else seed
            fields.setdefault("params", physical(X))
            fields.setdefault("outcome", _outcome(seed))
            record = TrialRecord(
                SEARCH, 0, X, seed, duration_s=1.5 + i / 3, trial_index=i, **fields
            )
            store.record_trial(run, record)

        search("sim", 0)  # as the engine writes it
        search("sim", 1, params={**physical(X), "psi": 1.4})  # hand-tuned
        extra = _outcome(seeds.trial_seed(0, config.name, 0, 2), fell=..., note={"slip": 1})
        search("sim", 2, outcome={**extra, "fitness": 2})  # an int, a key without column
        search("sim", 3, seed=12345)  # a seed of its own
        search("sim", 4, params=None)
        seed = seeds.reeval_seed(config.seed, config.name, 0, 1)
        nan = _outcome(seed, speed_mps=math.nan, wall_s=0.00004999)  # NaN: the column is NULL
        store.record_trial(
            "sim", TrialRecord(REEVAL, 0, X, seed, nan, 0.25, individual=0, repetition=1)
        )
        search("lab", 0, seed=seeds.trial_seed(config.seed, config.name, 0, 0))
    return db, config


def _rows(db: Path, table: str = "trials") -> list[tuple]:
    conn = sqlite3.connect(db)
    try:
        return conn.execute(f"SELECT * FROM {table} ORDER BY rowid").fetchall()
    finally:
        conn.close()


def _columns(db: Path, table: str = "trials") -> list[str]:
    conn = sqlite3.connect(db)
    try:
        return [r[1] for r in conn.execute(f"PRAGMA table_info({table})")]
    finally:
        conn.close()


def _export(db: Path, out: Path) -> list[list]:
    """Write db's archive to ``out``; its trials rows as the file holds them."""
    with open_store(db, read_only=True) as store:
        archive.write(archive.collect(store), out)
    lines = lzma.decompress(out.read_bytes()).decode().splitlines()
    start = next(i for i, line in enumerate(lines) if '"table":"trials"' in line)
    return [json.loads(line) for line in lines[start + 1 : start + 1 + len(_rows(db))]]


def test_what_is_left_out_is_what_rebuilds_exactly(tmp_path):
    db, config = _robot_store(tmp_path)
    columns = _columns(db)
    cells = _export(db, tmp_path / "robot.jsonl.xz")
    at = {c: columns.index(c) for c in ("params", "seed", "outcome", "duration_s")}
    sim, hand, extra, own_seed, no_params, reeval, lab = cells
    stored = _rows(db)
    # rebuilt: params and seed null, the outcome only the keys without a column
    assert sim[at["params"]] is None and sim[at["seed"]] is None
    assert sim[at["outcome"]] == {"message": "", "wall_s": 1.2346}
    assert sim[at["duration_s"]] == 1.5
    assert reeval[at["seed"]] is None and reeval[at["duration_s"]] == 0.25
    assert reeval[at["outcome"]]["wall_s"] == 0.0
    assert math.isnan(reeval[at["outcome"]]["speed_mps"])  # NaN is not the column's NULL
    # verbatim where the rebuild differs
    assert hand[at["params"]] == [stored[1][at["params"]]]
    assert json.loads(hand[at["params"]][0])["psi"] == 1.4
    residual = {"fitness": 2, "message": "", "note": {"slip": 1}, "wall_s": 1.2346}
    assert extra[at["outcome"]] == residual and type(extra[at["outcome"]]["fitness"]) is int
    assert own_seed[at["seed"]] == [12345] and "seed" not in own_seed[at["outcome"]]
    assert no_params[at["params"]] == [None]
    assert lab[at["params"]] == [stored[6][at["params"]]] and lab[at["seed"]] == [
        stored[6][at["seed"]]
    ]


def test_version_2_reads_back_every_cell_but_the_rounded_timings(tmp_path):
    db, _ = _robot_store(tmp_path)
    out = tmp_path / "robot.jsonl.xz"
    _export(db, out)
    copy = tmp_path / "copy.sqlite"
    assert main(["import", str(out), "--db", str(copy)]) == 0
    columns, stored, got = _columns(db), _rows(db), _rows(copy)
    assert got == [archive_rows.as_archived(columns, r) for r in stored]
    outcome, duration = columns.index("outcome"), columns.index("duration_s")
    for want, have in zip(stored, got, strict=True):
        assert have[:outcome] == want[:outcome] and have[duration + 1 :] == want[duration + 1 :]
        assert abs(have[duration] - want[duration]) <= 0.5e-4
        a, b = json.loads(want[outcome]), json.loads(have[outcome])
        assert abs(a.pop("wall_s") - b.pop("wall_s")) <= 0.5e-4
        assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    assert got[2][outcome] != stored[2][outcome]  # the text has the rounded wall_s ...
    assert got[2][outcome].replace("1.2346", "1.234567891") == stored[2][outcome]  # ... only
    again = tmp_path / "again.jsonl.xz"
    assert main(["export", "--db", str(copy), "--out", str(again)]) == 0
    assert again.read_bytes() == out.read_bytes()


def test_a_gaitopt_that_rebuilds_otherwise_refuses_the_file(tmp_path, monkeypatch, capsys):
    db, _ = _robot_store(tmp_path)
    out = tmp_path / "robot.jsonl.xz"
    _export(db, out)
    original = archive_rows.RunRebuild.params
    edited = lambda self, x: original(self, x).replace('"psi": ', '"psi": 1')  # noqa: E731
    monkeypatch.setattr(archive_rows.RunRebuild, "params", edited)
    capsys.readouterr()
    copy = tmp_path / "copy.sqlite"
    assert main(["import", str(out), "--db", str(copy)]) == 2
    err = capsys.readouterr().err
    assert "rows of 'trials' do not read back" in err and err.count("\n") == 1
    assert not copy.exists()


def _edit_trial(out: Path, edit) -> Path:
    lines = lzma.decompress(out.read_bytes()).decode().splitlines(keepends=True)
    first = next(i for i, line in enumerate(lines) if '"table":"trials"' in line) + 1
    row = json.loads(lines[first])
    edit(row)
    lines[first] = json.dumps(row, separators=(",", ":")) + "\n"
    bad = out.with_name("bad.jsonl.xz")
    bad.write_bytes(lzma.compress("".join(lines).encode()))
    return bad


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda row: row.__setitem__(9, row[9] + 1e-9), "do not read back"),  # fitness
        (lambda row: row.__setitem__(7, 5), "params neither null"),
        (lambda row: row.__setitem__(8, "7"), "seed neither null"),
        (lambda row: row.__setitem__(17, 1.5), "outcome neither"),
        (lambda row: row.__setitem__(0, "lab") or row.__setitem__(8, None), "cannot be rebuilt"),
        (lambda row: row.__setitem__(6, "[0.5]"), "cannot be rebuilt (x has 1 values"),
    ],
)
def test_a_bad_version_2_row_is_one_line_and_no_database(tmp_path, capsys, edit, message):
    db, _ = _robot_store(tmp_path)
    out = tmp_path / "robot.jsonl.xz"
    _export(db, out)
    bad = _edit_trial(out, edit)
    copy = tmp_path / "copy.sqlite"
    capsys.readouterr()
    assert main(["import", str(bad), "--db", str(copy)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not copy.exists()


def test_as_archived_rounds_only_the_timings_and_is_idempotent():
    columns = ("run", "x", "params", "fitness", "outcome", "duration_s")
    outcome = json.dumps({"fitness": 0.123456789, "wall_s": 2.00005001}, sort_keys=True)
    row = ("r", "[0.123456789]", None, 0.123456789, outcome, 0.99996)
    once = archive_rows.as_archived(columns, row)
    assert once[:4] == row[:4] and once[5] == 1.0
    assert once[4] == '{"fitness": 0.123456789, "wall_s": 2.0001}'
    assert archive_rows.as_archived(columns, once) == once
    unsorted = '{"wall_s": 2.00005001, "fitness": 1}'  # not the store's text: kept as it is
    assert archive_rows.as_archived(columns, (*row[:4], unsorted, 3))[4:] == (unsorted, 3)


def test_a_run_no_configuration_rebuilds_gets_no_rebuilder():
    rebuild = archive_rows.rebuilders(
        {
            "lab": json.dumps({"lab": {}, "name": "x"}),
            "broken": "{not json",
            "list": "[]",
            "other-version": json.dumps({"name": "x", "optimizer": {}}),
        }
    )
    assert rebuild == {"lab": None, "broken": None, "list": None, "other-version": None}
