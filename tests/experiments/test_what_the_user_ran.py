"""``status``, ``optimize`` and the dry run say what the user ran, and what it gave.

A run of ``gaitopt optimize`` is finished when its search is (it plans no
re-evaluations, until ``gaitopt experiment`` plays its protocol); a dry run that
would extend a run says so; ``optimize`` names the recommendation, the best single
trial and the start gait apart, and warns when the recommendation scores below it.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from gaitopt.cli import main
from gaitopt.experiments import config as cfg
from gaitopt.experiments import seeds, status
from gaitopt.experiments.objectives import make_objective, start_vector
from gaitopt.experiments.records import RunInfo

ONE = """
[[configuration]]
name = "one"
budget_trials = {budget}
start = "random"
problem = {{ name = "{problem}", n_dims = 4 }}
protocol = {{ episodes = 3, top_k = 2, reevals = 2 }}
optimizer = {{ method = "pso", preset = "pso2" }}
"""


def _toml(tmp_path: Path, problem: str, budget: int = 6) -> Path:
    path = tmp_path / f"{problem}.toml"
    path.write_text(ONE.format(problem=problem, budget=budget))
    return path


def _rows(db: Path, capsys) -> list[dict]:
    capsys.readouterr()
    assert main(["status", "--db", str(db), "--json"]) == 0
    return json.loads(capsys.readouterr().out)["runs"]


def test_a_finished_optimize_is_finished_and_an_experiment_extending_it_says_so(tmp_path, capsys):
    toml, db = _toml(tmp_path, "cliff"), tmp_path / "a.sqlite"
    common = ["--db", str(db), "--workers", "1", "--quiet"]
    assert main(["optimize", "--config", str(toml), *common]) == 0
    [row] = _rows(db, capsys)
    assert (row["state"], row["reeval_planned"], row["top_k"]) == ("finished", None, None)
    assert main(["status", "--db", str(db)]) == 0
    line = capsys.readouterr().out.splitlines()[-1].split()
    assert line[1:4] == ["1/1", "6/6", "-"] and line[-1] == "finished"

    assert main(["experiment", str(toml), "--db", str(db), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert (
        f"note: run 'one' plans 1 episode in {db} (made by gaitopt optimize: no "
        "re-evaluations); this experiment extends it to 3 (2 more)"
    ) in out
    assert main(["experiment", str(toml), *common]) == 0
    [row] = _rows(db, capsys)
    assert (row["state"], row["episodes_planned"], row["reeval_planned"]) == ("finished", 3, 12)
    assert main(["experiment", str(toml), "--db", str(db), "--dry-run"]) == 0
    assert "note:" not in capsys.readouterr().out  # nothing left to extend


def _info(name: str, search: int, reevals: int = 0, *, search_only: bool = False) -> RunInfo:
    identity = {
        "budget_trials": 10,
        "optimizer": {"method": "pgrl", "preset": "pgrl2", "settings": []},
        "protocol": {"top_k": 2, "reevals": 5},
    }
    return RunInfo(
        name, name, "x.toml", identity, 1, 0, 1, search, reevals, search_only=search_only
    )


def test_while_a_database_is_locked_runs_without_trials_wait_and_optimize_plans_its_search():
    rows = [
        status.status_row(_info("optimizing", 11 - 10, search_only=True), holder=77),
        status.status_row(_info("queued", 0), holder=77),
    ]
    assert [r["state"] for r in rows] == ["running (pid 77)", "waiting (pid 77 runs the database)"]
    # optimize runs 9 more search trials; the queued run 10 and its 2 * 5 re-evaluations
    assert [status.trials_left(r) for r in rows] == [9, 20]
    pace = status.running_pace(rows, [100.0 - i for i in range(5)])
    assert pace["trials_left"] == 29
    assert [status.status_row(_info("queued", 0))["state"]] == ["would resume"]  # no lock


@pytest.mark.parametrize(("budget", "below"), [(6, True), (12, False)])  # as these seeds give
def test_optimize_names_its_three_numbers_and_warns_below_the_start(
    budget, below, tmp_path, capsys
):
    toml, db = _toml(tmp_path, "sphere", budget), tmp_path / "o.sqlite"
    argv = ["optimize", "--config", str(toml), "--db", str(db), "--workers", "1", "--quiet"]
    assert main([*argv, "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    # the start gait's trials, worked out here from the seeds' own stream
    config = cfg.resolve(str(toml)).configurations[0]
    objective = make_objective(config)
    x0 = start_vector(dataclasses.replace(config, start="hand-tuned"))
    start = [objective(x0, seeds.start_seed(config.seed, "one", r))["fitness"] for r in range(3)]
    assert result["start"] == {"mean_fitness": pytest.approx(sum(start) / 3), "samples": 3}
    mean = result["best"]["mean_fitness"]
    assert result["below_start"] == (mean < result["start"]["mean_fitness"])
    assert result["best_trial"]["fitness"] >= mean  # one trial, the luckiest
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert f"recommended vector (the result): mean fitness {mean:.3f}" in out
    assert f"best single trial: {result['best_trial']['fitness']:.3f}" in out
    assert ("warning: the recommended vector scores below the start vector" in out) == (
        result["below_start"]
    )
    assert result["below_start"] == below


def test_the_parameter_table_names_every_column():
    from gaitopt.experiments.tables import params_table
    from gaitopt.params import DEFAULTS

    table = params_table(DEFAULTS.as_dict(), ("psi",), DEFAULTS).splitlines()
    assert table[0].split() == ["parameter", "value", "unit", "start", "searched"]
    assert table[2].split()[-1] == "yes" and table[3].split()[-1] != "yes"
