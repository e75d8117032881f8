"""gaitopt stress --robot FILE: the whole ladder on a team's robot, in proportion to it.

The robot is ``examples/robots/kid_big`` (0.87 m, 5.35 kg, servos Jupp's scaled);
walks are short (0.2 m), one or two seeds, one worker.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from gaitopt import params as gait_params
from gaitopt.cli import main
from gaitopt.definition import world as worlds
from gaitopt.definition.robot import robot_from_file
from gaitopt.definition.trial import TrialDefinition
from gaitopt.robots import describe, file_fields
from gaitopt.stress import conditions as cond
from gaitopt.stress.gaits import GaitSourceError, from_json_file, hand_tuned, parse_assignments

BIG = Path(__file__).resolve().parents[2] / "examples" / "robots" / "kid_big.toml"


@pytest.fixture(scope="module")
def kid():
    return robot_from_file(str(BIG))


def test_the_ladder_on_a_file_robot_is_jupps_in_proportion_to_it(kid):
    ladder = {c.name: c for c in cond.default_ladder(kid)}
    jupps = cond.default_ladder()
    kg = float(f"{0.1 * kid.description().mass_kg / describe().mass_kg:.2g}")
    assert kg == 0.24  # 5.35 kg against Jupp's 2.27: 0.1 kg becomes 0.24
    assert list(ladder) == [c.name.replace("0.1 kg", "0.24 kg") for c in jupps]
    for mine, jupp in zip(ladder.values(), jupps, strict=True):
        assert (mine.robot.file, mine.robot.sha256, mine.robot.name) == (
            kid.file,
            kid.sha256,
            kid.name,
        )
        assert mine.world == jupp.world  # the worlds are the world's, whatever the robot
        mine.robot.description()  # every variant builds
    own = file_fields(kid.file, kid.sha256)
    assert ladder["model"].robot == kid and ladder["pushes 2x"].robot == kid
    weak = dict(ladder["servos 20% weaker"].robot.overrides)
    assert weak == {"leg_servo.stall_torque_nm": 0.8 * own["leg_servo.stall_torque_nm"]}
    b = dict(ladder["robot B, pushes 2x"].robot.overrides)
    assert b == {
        "trunk_payload_kg": kg,
        "leg_servo.stall_torque_nm": 0.8 * own["leg_servo.stall_torque_nm"],
        "leg_servo.kp_nm_per_rad": 0.8 * own["leg_servo.kp_nm_per_rad"],
        "leg_servo.backlash_rad": math.radians(2.0),
    }
    assert ladder["robot B"].robot.description().mass_kg == pytest.approx(5.35 + kg)


def test_stress_on_a_file_robot_walks_its_scaled_hand_tuned_gait(kid, capsys):
    from gaitopt.sim.trial import run_trial

    args = ["stress", "--robot", str(BIG), "--seeds", "1", "--d-exp", "0.2",
            "--workers", "1", "--json"]  # fmt: skip
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["robot"]["file"] == str(BIG) and out["robot"]["sha256"] == kid.sha256
    assert len(out["cells"]) == len(out["conditions"]) == 9
    assert all(c["robot"]["sha256"] == kid.sha256 for c in out["conditions"])
    # the hand-tuned gait is Jupp's scaled to the robot, and the model is the file's robot
    gait = hand_tuned(robot=kid).params
    assert gait == gait_params.scaled_defaults(kid.gait_scale()) != gait_params.DEFAULTS
    walk = run_trial(gait, TrialDefinition(robot=kid, d_exp_m=0.2), 0)
    model = out["cells"][0]
    assert model["condition"] == "model" and model["median_speed_mps"] == walk.speed_mps
    # the variants are walked: the robot with gear play is not the model
    speeds = {c["condition"]: c["median_speed_mps"] for c in out["cells"]}
    assert speeds["gear play 2 deg"] != speeds["model"]


def test_gaits_given_for_a_file_robot_are_in_its_ranges(kid, tmp_path):
    scaled = {p.name: p for p in kid.parameters()}
    jupp_only = gait_params.lookup("psi").high  # inside Jupp's range, above the kid's
    assert jupp_only > scaled["psi"].high
    with pytest.raises(GaitSourceError, match="psi"):
        parse_assignments([f"psi={jupp_only}"], kid)
    path = tmp_path / "gaits.json"
    path.write_text(json.dumps({"slow": {"psi": scaled["psi"].low}}))
    [slow] = from_json_file(path, kid)
    start = gait_params.scaled_defaults(kid.gait_scale())
    assert slow.params == start.replace(psi=scaled["psi"].low)  # the rest: the kid's defaults
    path.write_text(json.dumps({"fast": {"psi": jupp_only}}))
    with pytest.raises(GaitSourceError, match="psi"):
        from_json_file(path, kid)


def test_a_family_file_changes_the_numbers_of_the_robot_it_walks(kid, tmp_path, capsys):
    path = tmp_path / "family.toml"
    path.write_text(
        '[[condition]]\nname = "heavy"\nrobot = { trunk_payload_kg = 0.3 }\n'
        "world = { push_force_max_n = 3.0 }\n"
        '[[sampled]]\nname = "worn"\nsamples = 2\n'
        'robot = { "leg_servo.backlash_rad" = [0.0, 0.05] }\n'
    )
    heavy, *worn = cond.load_family(path, kid)
    assert heavy.robot.file == kid.file and heavy.robot.sha256 == kid.sha256
    assert heavy.robot.overrides == (("trunk_payload_kg", 0.3),)
    assert heavy.world == worlds.World(**{**worlds.NOMINAL.__dict__, "push_force_max_n": 3.0})
    assert [w.name for w in worn] == ["worn 1", "worn 2"]
    assert all(0.0 <= dict(w.robot.overrides)["leg_servo.backlash_rad"] <= 0.05 for w in worn)
    for text, message in (
        ('robot = { name = "jupp" }', "walk robot kid-big (--robot)"),
        ("robot = { wings = 2.0 }", "robot kid-big has no field 'wings'"),
        ('robot = { "leg_servo.stall_torque_nm" = 0.0 }', "must be above 0"),
    ):
        path.write_text(f'[[condition]]\nname = "x"\n{text}\n')
        with pytest.raises(cond.FamilyError, match=re.escape(message)):
            cond.load_family(path, kid)
        args = ["stress", "--robot", str(BIG), "--family", str(path), "--seeds", "1"]
        assert main(args) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0]


RUNS_TOML = """
[[configuration]]
name = "jupp-run"
budget_trials = 2
optimizer = {{ method = "random" }}
protocol = {{ episodes = 1, top_k = 1, reevals = 1 }}
[configuration.trial]
d_exp_m = 0.2
time_limit_s = 3.0

[[configuration]]
name = "kid-run"
budget_trials = 2
optimizer = {{ method = "random" }}
protocol = {{ episodes = 1, top_k = 1, reevals = 1 }}
[configuration.trial]
d_exp_m = 0.2
time_limit_s = 3.0
[configuration.trial.robot]
file = "{file}"
"""


def test_a_stored_runs_gaits_walk_only_the_robot_it_ran_on(kid, tmp_path, capsys):
    from gaitopt.experiments.opening import open_store
    from gaitopt.stress.gaits import recommended

    toml = tmp_path / "runs.toml"
    toml.write_text(RUNS_TOML.format(file=BIG))
    db = tmp_path / "runs.sqlite"
    assert main(["experiment", str(toml), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    with open_store(db, read_only=True) as store:
        kid_run = next(i.name for i in store.runs() if i.name.startswith("kid-run"))
        jupp_run = next(i.name for i in store.runs() if i.name.startswith("jupp-run"))
    [gait] = recommended(db, kid_run, robot=kid)
    gait.params.validate(kid.parameters())  # in the kid's ranges
    capsys.readouterr()
    common = ["--db", str(db), "--seeds", "1", "--d-exp", "0.2", "--workers", "1"]
    for args, message in (
        (["--run", jupp_run, "--robot", str(BIG)], f"run {jupp_run!r} walked robot jupp, not"),
        (["--run", kid_run], f"give --robot {BIG}"),
    ):
        assert main(["stress", *args, *common]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
    args = ["stress", "--run", kid_run, "--robot", str(BIG), "--family", str(_model_only(tmp_path))]
    assert main([*args, *common, "--json"]) == 0
    cells = json.loads(capsys.readouterr().out)["cells"]
    assert [c["gait"] for c in cells] == ["hand-tuned", f"{kid_run} e1"]


def _model_only(tmp_path: Path) -> Path:
    path = tmp_path / "model.toml"
    path.write_text('[[condition]]\nname = "model"\n')
    return path


def test_a_run_of_an_edited_file_is_another_robot(kid):
    from gaitopt.stress.gaits import _check_robot

    stored = {"trial": {"robot": {**kid.as_dict(), "sha256": "0" * 64}}}
    with pytest.raises(GaitSourceError, match="as it was then"):
        _check_robot("old", stored, kid)
    _check_robot("same", {"trial": {"robot": kid.as_dict()}}, kid)
    _check_robot("jupp", {"trial": {"robot": {"name": "jupp", "overrides": []}}}, cond.NOMINAL)
