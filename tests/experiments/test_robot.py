"""Smoke tests on the simulated robot: the paper's configurations run end to end."""

from __future__ import annotations

import json

import pytest

from gaitopt.cli import main
from gaitopt.experiments.opening import open_store
from gaitopt.params import DEFAULTS, P1

pytest.importorskip("mujoco")


def test_optimize_with_no_configuration_runs_pgrl2_on_the_robot(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["optimize", "--trials", "2", "--workers", "1", "--quiet", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["run"] == "pgrl2[budget_trials=2]" and result["trials"] == 2
    assert set(result["best"]["params"]) == set(DEFAULTS.as_dict())
    with open_store(tmp_path / "runs" / "gaitopt.sqlite", create=False) as store:
        trials = list(store.iter_trials())
    assert len(trials) == 2
    first = trials[0]
    assert first["reason"] and first["distance_m"] is not None and first["time_s"] > 0
    params = json.loads(first["params"])
    untouched = set(DEFAULTS.as_dict()) - set(P1.names)
    assert all(params[n] == getattr(DEFAULTS, n) for n in untouched)


def test_experiment_with_the_phase_reset_off_and_the_reference(tmp_path, capsys):
    db = tmp_path / "r.sqlite"
    common = [
        "--db",
        str(db),
        "--workers",
        "1",
        "--quiet",
        "--episodes",
        "1",
        "--top",
        "1",
        "--reevals",
        "1",
    ]
    assert main(["experiment", "pgrl-ss-nopr", "--trials", "2", *common]) == 0
    assert main(["experiment", "hand-tuned", *common, "--json"]) == 0
    capsys.readouterr()
    assert main(["status", "--db", str(db), "--json"]) == 0
    runs = {r["run"]: r for r in json.loads(capsys.readouterr().out)["runs"]}
    assert runs["pgrl-ss-nopr[budget_trials=2,top_k=1,reevals=1]"]["search_trials"] == 2
    assert runs["hand-tuned[top_k=1,reevals=1]"]["reeval_trials"] == 1
    assert all(r["state"] == "finished" for r in runs.values())
