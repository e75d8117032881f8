"""gaitopt stress: paired, reproducible walks over conditions; families checked."""

from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor

import pytest

from gaitopt.cli import main
from gaitopt.definition import world as worlds
from gaitopt.definition.trial import TrialDefinition
from gaitopt.params import DEFAULTS
from gaitopt.stress import conditions as cond
from gaitopt.stress.gaits import GaitSourceError, from_json_file, parse_assignments
from gaitopt.stress.walks import Gait, stress, wilson_interval

SHORT = TrialDefinition(d_exp_m=0.25, time_limit_s=6.0)


def test_wilson_interval_against_worked_examples():
    low, high = wilson_interval(2, 20)  # the textbook 2 of 20: 0.0279 to 0.3010
    assert low == pytest.approx(0.02787, abs=1e-4) and high == pytest.approx(0.30103, abs=1e-4)
    low, high = wilson_interval(0, 20)  # none of 20: up to 16.1 %
    assert low == 0.0 and high == pytest.approx(0.16113, abs=1e-4)
    assert wilson_interval(20, 20)[1] == 1.0
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def _gaits() -> list[Gait]:
    return [Gait("hand-tuned", DEFAULTS), Gait("fast", DEFAULTS.replace(psi=2.2, a_swing=0.15))]


def _conditions() -> list[cond.Condition]:
    ladder = {c.name: c for c in cond.default_ladder()}
    return [ladder["model"], ladder["robot B, pushes 2x"]]


def test_stress_is_paired_and_reproducible_whatever_the_workers():
    seeds = range(5, 8)
    here = stress(_gaits(), _conditions(), seeds, base=SHORT)
    again = stress(_gaits(), _conditions(), seeds, base=SHORT)
    with ProcessPoolExecutor(max_workers=2) as pool:
        pooled = stress(_gaits(), _conditions(), seeds, base=SHORT, executor=pool)
    assert here == again == pooled
    assert [(c.condition, c.gait) for c in here] == [
        ("model", "hand-tuned"),
        ("model", "fast"),
        ("robot B, pushes 2x", "hand-tuned"),
        ("robot B, pushes 2x", "fast"),
    ]
    for cell in here:  # every gait meets the same seeds
        assert [w.seed for w in cell.walks] == list(seeds)
    # the conditions are walked as declared: robot B with stronger pushes is not the model
    model, hard = here[0], here[2]
    assert [w.distance_m for w in model.walks] != [w.distance_m for w in hard.walks]


def test_the_ladder_holds_what_its_names_say():
    ladder = {c.name: c for c in cond.default_ladder()}
    assert ladder["model"].world == worlds.NOMINAL and ladder["model"].robot.overrides == ()
    assert ladder["pushes 2x"].world.push_force_max_n == pytest.approx(3.0)
    assert ladder["pushes 2x"].world.push_rate_hz == 0.5  # every 2 s
    assert ladder["pushes 3.3x"].push_factor == pytest.approx(10 / 3)
    b = dict(ladder["robot B"].robot.overrides)
    assert b["trunk_payload_kg"] == 0.1 and b["leg_servo.stall_torque_nm"] == 1.6
    for c in ladder.values():
        c.robot.description()  # every variant builds


def _family(tmp_path, text: str):
    path = tmp_path / "family.toml"
    path.write_text(text)
    return cond.load_family(path)


def test_a_family_file_lists_and_samples_conditions_reproducibly(tmp_path):
    text = """
seed = 3
[[condition]]
name = "heavy"
robot = { trunk_payload_kg = 0.1 }
world = { push_force_max_n = 3.0 }
[[sampled]]
name = "near"
samples = 4
robot = { trunk_payload_kg = [0.0, 0.1] }
world = { friction_range = [[0.5, 0.6], [0.8, 0.9]], push_rate_hz = 0.5 }
"""
    family = _family(tmp_path, text)
    assert [c.name for c in family] == ["heavy", "near 1", "near 2", "near 3", "near 4"]
    assert family == _family(tmp_path, text)
    payloads = [dict(c.robot.overrides)["trunk_payload_kg"] for c in family[1:]]
    assert all(0.0 <= p <= 0.1 for p in payloads) and len(set(payloads)) == 4
    for c in family[1:]:
        low, high = c.world.friction_range
        assert 0.5 <= low <= 0.6 and 0.8 <= high <= 0.9 and c.world.push_rate_hz == 0.5


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[[condition]]\nname = "x"\nworld = { friction_range = [0.9, 0.5] }', "above high"),
        ('[[condition]]\nname = "x"\nrobot = { trunk_payload_kg = -0.1 }', ">= 0"),
        ('[[condition]]\nname = "x"\nworld = { friction_range = [0.0, 0.5] }', "above 0"),
        ('[[sampled]]\nname = "x"\nrobot = { trunk_payload_kg = [0.2, 0.1] }', "above high"),
        ('[[condition]]\nname = "x"\nrobot = { wings = 2 }', "no field 'wings'"),
        ('[[condition]]\nname = "x"\n[[condition]]\nname = "x"', "used twice"),
        ("seed = 1", "declares no"),
        ("[[condition", "not valid TOML"),
    ],
)
def test_an_impossible_family_is_refused_in_one_line_with_exit_2(tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(cond.FamilyError, match=message):
        cond.load_family(path)
    assert main(["stress", "--family", str(path), "--seeds", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_gaits_from_a_file_and_from_set_are_checked(tmp_path):
    path = tmp_path / "gaits.json"
    path.write_text(json.dumps({"quick": {"psi": 2.0}, "slow": {"psi": 1.4}}))
    gaits = from_json_file(path)
    assert [(g.name, g.params.psi) for g in gaits] == [("quick", 2.0), ("slow", 1.4)]
    assert gaits[0].params.a_swing == DEFAULTS.a_swing
    path.write_text(json.dumps({"bad": {"psi": 9.0}}))
    with pytest.raises(GaitSourceError, match="psi"):
        from_json_file(path)
    with pytest.raises(GaitSourceError, match="given twice"):
        parse_assignments(["psi=1.8", "psi=2.0"])


def test_the_command_prints_the_cells_as_json(tmp_path, capsys):
    family = tmp_path / "f.toml"
    family.write_text(
        '[[condition]]\nname = "model"\n[[condition]]\nname = "pushed"\n'
        "world = { push_force_max_n = 3.0 }\n"
    )
    args = ["stress", "--family", str(family), "--seeds", "2", "--d-exp", "0.25",
            "--set", "psi=2.0", "--workers", "1", "--json"]  # fmt: skip
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    cells = out["cells"]
    assert [(c["condition"], c["gait"]) for c in cells] == [
        ("model", "hand-tuned"),
        ("model", "hand-tuned with psi=2"),
        ("pushed", "hand-tuned"),
        ("pushed", "hand-tuned with psi=2"),
    ]
    for c in cells:
        assert c["walks"] == 2 and c["seeds"] == [0, 1] and 0 <= c["falls"] <= 2
        low, high = c["fall_rate_95"]
        assert 0.0 <= low <= c["falls"] / 2 <= high <= 1.0


def test_out_keeps_the_cells_and_the_conditions_beside_the_table(tmp_path, capsys):
    out = tmp_path / "cells.json"
    args = ["stress", "--seeds", "1", "--d-exp", "0.2", "--workers", "1", "--out", str(out)]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert "robot B" in printed and "0..0" in printed
    data = json.loads(out.read_text())
    names = [c["name"] for c in data["conditions"]]
    assert names == [c.name for c in cond.default_ladder()]
    assert len(data["cells"]) == len(names) and data["step_feedback"] is False
    assert main([*args[:-2], "--out", str(tmp_path / "cells.txt")]) == 2  # not .json


RUN_TOML = """
[[configuration]]
name = "tiny"
budget_trials = 3
optimizer = { method = "random" }
protocol = { episodes = 2, top_k = 1, reevals = 1 }
[configuration.trial]
d_exp_m = 0.2
time_limit_s = 4.0
"""


def test_a_stored_runs_recommendations_are_walked_by_episode(tmp_path, capsys):
    """--run takes each finished episode's recommendation, as gaitopt reevaluate does."""
    from gaitopt.experiments import config as cfg
    from gaitopt.experiments import reevaluate
    from gaitopt.experiments.opening import open_store
    from gaitopt.stress.gaits import recommended

    toml = tmp_path / "tiny.toml"
    toml.write_text(RUN_TOML)
    db = tmp_path / "tiny.sqlite"
    assert main(["experiment", str(toml), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    gaits = recommended(db, "tiny")
    assert [g.name for g in gaits] == ["tiny e1", "tiny e2"]
    with open_store(db, read_only=True) as store:
        [info] = [i for i in store.runs() if i.name == "tiny"]
        target = reevaluate.target(store, info)
        picks = [c for c in reevaluate.choices(store, target, [3]) if c.kind == "recommended"]
    config = cfg.from_identity(info.identity)
    from gaitopt.experiments.objectives import make_objective

    physical = make_objective(config).physical
    for gait, choice in zip(gaits, sorted(picks, key=lambda c: c.episode), strict=True):
        assert gait.params.as_dict() == physical(choice.x)
    assert [g.name for g in recommended(db, "tiny", episode=2, at=2)] == ["tiny e2 @2"]
    with pytest.raises(GaitSourceError, match="no finished episode 3"):
        recommended(db, "tiny", episode=3)
    with pytest.raises(GaitSourceError, match="no run 'nope'"):
        recommended(db, "nope")
    args = ["stress", "--run", "tiny", "--episode", "1", "--db", str(db), "--seeds", "1",
            "--d-exp", "0.2", "--workers", "1", "--json"]  # fmt: skip
    capsys.readouterr()
    assert main(args) == 0
    cells = json.loads(capsys.readouterr().out)["cells"]
    assert {c["gait"] for c in cells} == {"hand-tuned", "tiny e1"}


def test_an_episode_still_running_gives_its_recommendation_after_the_trials_it_has(tmp_path):
    """--at N takes every episode that has got to trial N, finished or not: its
    recommendation after N trials is what it would be in a finished episode."""
    import sqlite3

    from gaitopt.stress.gaits import recommended

    toml = tmp_path / "tiny.toml"
    toml.write_text(
        RUN_TOML.replace("budget_trials = 3", "budget_trials = 5").replace(
            '{ method = "random" }', '{ method = "random", settings = { batch = 1 } }'
        )
    )
    db = tmp_path / "tiny.sqlite"
    assert main(["experiment", str(toml), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    finished = {g.name: g for g in recommended(db, "tiny", at=2)}
    # episode 2 as a run stopped after its third trial leaves it: not finished
    conn = sqlite3.connect(db)
    with conn:
        conn.execute("DELETE FROM trials WHERE run='tiny' AND episode=1 AND trial_index>=3")
        conn.execute("UPDATE episodes SET status='running' WHERE run='tiny' AND episode=1")
    conn.close()
    assert [g.name for g in recommended(db, "tiny")] == ["tiny e1"]  # the budget: finished only
    running = {g.name: g for g in recommended(db, "tiny", at=2)}
    assert running == finished  # e2 after 2 trials: the same gait as before the cut
    assert [g.name for g in recommended(db, "tiny", at=3, episode=2)] == ["tiny e2 @3"]
    with pytest.raises(GaitSourceError, match="episode 2 has not got to trial 4"):
        recommended(db, "tiny", at=4, episode=2)
    with pytest.raises(GaitSourceError, match="no finished episode 2"):
        recommended(db, "tiny", episode=2)
    # a running episode whose replay differs (not only a batch not yet stored) is an
    # error, not an episode left out without a word
    conn = sqlite3.connect(db)
    where = "run='tiny' AND phase='search' AND episode=1 AND trial_index=0"
    with conn:
        (x,) = conn.execute(f"SELECT x FROM trials WHERE {where}").fetchone()
        moved = [min(1.0, v + 0.1) if i == 0 else v for i, v in enumerate(json.loads(x))]
        conn.execute(f"UPDATE trials SET x = ? WHERE {where}", (json.dumps(moved),))
    conn.close()
    with pytest.raises(GaitSourceError, match="another vector"):
        recommended(db, "tiny", at=2)
