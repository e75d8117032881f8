"""How sure race-cma says it is: the maths of one episode, and the section of findings."""

from __future__ import annotations

import json
import math
import sqlite3

import pytest

from gaitopt.report.calibration import episode_check
from tests.report.helpers import findings_of, run_group


def test_one_episode_d_and_z_use_both_errors():
    # E = 1.0 +- 0.1 against re-evaluations 0.8 and 1.0: m = 0.9, s / sqrt(2) = 0.1
    check = episode_check(1.0, 0.1, [0.8, 1.0])
    assert check.error == pytest.approx(0.1)
    assert check.z == pytest.approx(0.1 / math.hypot(0.1, 0.1))
    assert episode_check(1.2, 0.0, [1.0, 1.0]).z == math.inf  # sure, and wrong
    assert episode_check(0.8, 0.0, [1.0]).z == -math.inf
    assert episode_check(1.0, 0.0, [1.0, 1.0]).z == 0.0
    with pytest.raises(ValueError, match="no re-evaluations"):
        episode_check(1.0, 0.1, [])


CALIBRATION_TOML = """
description = "race-cma and PSO on a synthetic cliff"
[defaults]
budget_trials = 60
problem = { name = "cliff", n_dims = 3 }
protocol = { episodes = 3, top_k = 2, reevals = 2 }
[[configuration]]
name = "race"
optimizer = { method = "race-cma" }
[[configuration]]
name = "swarm"
optimizer = { method = "pso", preset = "pso1" }
"""

HEADING = "## How sure race-cma says it is"


def _rows(out: str) -> list[list[str]]:
    section = out.split(HEADING)[1].split("\n## ")[0]
    return [
        [c.strip() for c in line.strip("|").split("|")]
        for line in section.splitlines()
        if line.startswith("| ") and not line.startswith("| run ")
    ]


def test_findings_says_how_sure_race_cma_was_once_its_recommendations_are_re_evaluated(
    tmp_path, capsys
):
    from gaitopt.cli import main
    from gaitopt.experiments import reevaluate
    from gaitopt.experiments.opening import open_store

    db = run_group(tmp_path, "peers", CALIBRATION_TOML)  # a group findings reads
    assert HEADING not in findings_of(db, capsys)  # nothing re-evaluated yet: no section
    argv = ["reevaluate", "--db", str(db), "--group", str(tmp_path / "peers.toml"), "--quiet"]
    assert main([*argv, "--at", "30", "60"]) == 0
    rows = _rows(findings_of(db, capsys))
    assert [r[:3] for r in rows] == [["race", "30", "3"], ["race", "60", "3"]]  # PSO: none
    inside, of = rows[1][5].split("/")
    assert of == "3" and 0 <= int(inside) <= 3
    # the mean of E - m at 60, by hand from the stored estimates and re-evaluations
    with open_store(db, read_only=True) as store:
        extra = store.extra_reevals("race", kind=reevaluate.RECOMMENDED, at_trials=60)
        searched = {e: store.search_trials("race", e) for e in range(3)}
    gaps, shifts, own_trials = [], [], 0
    for episode in range(3):
        mine = [r for r in extra if r.episode == episode]
        gaps.append(mine[0].chosen_mean - sum(r.fitness for r in mine) / len(mine))
        # the recommended vector's own search trials (race-cma asks it again and again)
        own = [t.fitness for t in searched[episode].values() if t.x == mine[0].x]
        assert len(own) == mine[0].chosen_samples
        shifts.append(mine[0].chosen_mean - sum(own) / len(own))
        own_trials += len(own)
    mean = sum(gaps) / 3
    sem = math.sqrt(sum((g - mean) ** 2 for g in gaps) / 2 / 3)
    assert rows[1][4].split(",")[0] == f"{mean:+.3f} +- {sem:.3f}"
    assert rows[1][7] == f"{sum(shifts) / 3:+.3f}"
    # a synthetic trial reports its value only (no "fell"): no falls counted
    assert rows[1][8] == f"0 of {own_trials}, 0 of 6"
    # one of the recommended gait's search trials and one of its re-evaluations marked
    # as falls (fitness untouched, so the replay holds): each counted where it belongs
    own_index = next(i for i, t in searched[0].items() if t.x == extra[0].x and i < 60)
    fell = "fell=1, outcome=json_set(outcome, '$.fell', json('true'))"
    with sqlite3.connect(db) as conn:
        conn.execute(
            f"UPDATE trials SET {fell} WHERE run='race' AND phase='search' AND episode=0 "
            "AND trial_index=?",
            (own_index,),
        )
        conn.execute(
            f"UPDATE extra_reevals SET {fell} WHERE run='race' AND episode=0 AND "
            "at_trials=60 AND kind='recommended' AND repetition=0"
        )
    rows = _rows(findings_of(db, capsys))
    assert rows[1][8] == f"1 of {own_trials}, 1 of 6"

    # a stored trial that the optimiser would not have asked for: one line, exit 2
    with sqlite3.connect(db) as conn:
        (x,) = conn.execute(
            "SELECT x FROM trials WHERE run='race' AND episode=0 AND trial_index=3"
        ).fetchone()
        moved = [v + 0.01 for v in json.loads(x)]
        conn.execute(
            "UPDATE trials SET x=? WHERE run='race' AND episode=0 AND trial_index=3",
            (json.dumps(moved),),
        )
    capsys.readouterr()
    assert main(["findings", "--db", str(db)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'race'" in err[0] and "trial 4" in err[0]
