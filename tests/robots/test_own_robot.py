"""A team's own robot: its description file read, checked and made walkable.

The two robots of ``examples/robots`` are not Jupp and not made by Jupp's builder:
``kid_big`` (0.87 m, 5.35 kg, its own joint names and order, knees and the right
leg's roll joints about reversed axes) and ``kid_offset`` (yaw, pitch, then roll at
the hip, each on its own offset, no arm or trunk servos, an ankle zero offset).
Broken variants are made from them in a temporary directory.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from gaitopt import params as gait_params
from gaitopt.cli import main
from gaitopt.definition import world as worlds
from gaitopt.definition.robot import NOMINAL, RobotChoice, robot_from_dict, robot_from_file
from gaitopt.definition.trial import TrialDefinition
from gaitopt.robots import build_file, describe
from gaitopt.robots.own import TARGET_ROLES, RobotFileError, read

ROBOTS = Path(__file__).resolve().parents[2] / "examples" / "robots"
BIG = ROBOTS / "kid_big.toml"
OFFSET = ROBOTS / "kid_offset.toml"


def _variant(tmp_path: Path, source: Path, edit_toml=None, edit_xml=None, name="v") -> Path:
    """A copy of a test robot with its TOML and/or MJCF text edited."""
    xml = source.with_suffix(".xml")
    xml_text = xml.read_text()
    if edit_xml is not None:
        xml_text = edit_xml(xml_text)
    (tmp_path / xml.name).write_text(xml_text)
    toml_text = source.read_text()
    if edit_toml is not None:
        toml_text = edit_toml(toml_text)
    path = tmp_path / f"{name}.toml"
    path.write_text(toml_text)
    return path


def _replace(old: str, new: str):
    def edit(text: str) -> str:
        assert old in text, old
        return text.replace(old, new)

    return edit


def test_the_gait_engines_roles_are_the_descriptions():
    from gaitopt.gait.engine import TARGET_ROLES as ENGINE_ROLES

    assert TARGET_ROLES == ENGINE_ROLES


# --- the description and what is read off the model ------------------------------------


def test_the_mapping_is_read_with_signs_and_offsets():
    big = read(BIG)
    assert big.role("knee_left").joint == "l_knee" and big.role("knee_left").sign == -1
    assert big.role("hip_roll_right").sign == -1 and big.role("hip_roll_left").sign == 1
    offset = read(OFFSET)
    assert offset.role("ankle_pitch_left").offset_rad == pytest.approx(0.1)
    assert offset.role("elbow_left") is None and offset.role("trunk_pitch") is None


def test_leg_lengths_hips_and_mass_come_from_the_model():
    big, offset = build_file(str(BIG)), build_file(str(OFFSET))
    assert big.leg_length_m == pytest.approx(0.38)
    assert big.hip_half_width_m == pytest.approx(0.055)
    assert big.mass_kg == pytest.approx(5.35)
    # the hip pitch axis sits above the roll axis: the thigh is 30 mm of hip and 110 of tube
    assert offset.legs["left"].thigh_m == pytest.approx(0.14)
    assert offset.leg_length_m == pytest.approx(0.28)
    assert offset.hip_half_width_m == pytest.approx(0.05)


def test_gaitopt_adds_servos_gyro_sole_sensing_and_floor():
    import mujoco

    built = build_file(str(OFFSET))
    model = mujoco.MjModel.from_xml_string(built.xml)
    assert model.nu == 12  # the legs' servos; no arms, no trunk joint
    assert model.sensor("gaitopt_gyro").type == mujoco.mjtSensor.mjSENS_GYRO
    assert model.site(int(model.sensor("gaitopt_gyro").objid[0])).name == "IMU"  # the declared site
    touch = [model.sensor(i).name for i in range(model.nsensor) if model.sensor(i).type == 0]
    assert sorted(touch) == sorted(
        f"gaitopt_fsr_{s}_{w}" for s in ("left", "right") for w in ("inner", "outer")
    )
    assert model.geom("gaitopt_floor").type == mujoco.mjtGeom.mjGEOM_PLANE
    knee = model.actuator("gaitopt_knee_left")
    assert list(knee.ctrlrange) == pytest.approx([-0.05, 2.6])  # the joint's declared range
    assert knee.forcerange[1] == pytest.approx(3.0)  # the file's [servo] stall torque


def test_the_servo_map_turns_engine_angles_into_the_models():
    built = build_file(str(BIG))
    by_name = dict(zip(built.actuator_names, built.servo_map, strict=True))
    index, sign, offset = by_name["gaitopt_knee_left"]
    assert TARGET_ROLES[index] == "knee_left" and sign == -1 and offset == 0.0
    _, _, ankle_offset = dict(
        zip(build_file(str(OFFSET)).actuator_names, build_file(str(OFFSET)).servo_map, strict=True)
    )["gaitopt_ankle_pitch_right"]
    assert ankle_offset == pytest.approx(0.1)


def test_an_edited_file_is_another_robot_and_a_stored_one_must_still_be_its_file(tmp_path):
    path = _variant(tmp_path, BIG)
    before = robot_from_file(str(path))
    stored = before.as_dict()
    assert stored["file"] == str(path) and len(stored["sha256"]) == 64
    assert robot_from_dict(stored) == before
    text = path.read_text().replace('name = "kid-big"', 'name = "kid-big-2"')
    path.write_text(text)
    after = robot_from_file(str(path))
    assert after != before and after.sha256 != before.sha256
    assert TrialDefinition(robot=after).identity() != TrialDefinition(robot=before).identity()
    with pytest.raises(ValueError, match="changed since this run was stored"):
        robot_from_dict(stored)


def test_a_configuration_names_a_robot_file_and_the_numbers_it_changes(tmp_path):
    choice = robot_from_dict({"file": str(BIG)})
    assert choice.name == "kid-big" and choice.file == str(BIG) and choice.overrides == ()
    heavy = robot_from_dict({"file": str(BIG), "trunk_payload_kg": 0.1})
    assert heavy.overrides == (("trunk_payload_kg", 0.1),) and heavy.sha256 == choice.sha256
    with pytest.raises(ValueError, match="name is in the file"):
        robot_from_dict({"file": str(BIG), "name": "jupp"})
    with pytest.raises(ValueError, match="robot kid-big has no field 'wings'"):
        robot_from_dict({"file": str(BIG), "wings": 2.0})


# --- variants of a file robot: its numbers changed -----------------------------------

PLAY_RAD = math.radians(2.0)


def test_a_variant_changes_the_servos_and_adds_a_payload_on_the_files_model():
    import mujoco

    base = build_file(str(BIG))
    variant = build_file(
        str(BIG), "", (("leg_servo.stall_torque_nm", 5.0), ("trunk_payload_kg", 0.2))
    )
    assert variant.mass_kg == pytest.approx(base.mass_kg + 0.2)
    # the servos are scaled from the robot without its payload; the arms keep theirs
    assert variant.leg_servo == {**base.leg_servo, "stall_torque_nm": 5.0}
    assert variant.arm_servo == base.arm_servo
    model = mujoco.MjModel.from_xml_string(variant.xml)
    assert list(model.actuator("gaitopt_knee_left").forcerange) == [-5.0, 5.0]
    elbow = model.actuator("gaitopt_elbow_left").forcerange[1]
    assert elbow == pytest.approx(base.arm_servo["stall_torque_nm"], rel=1e-4)
    payload = model.body("gaitopt_payload")
    assert model.body(int(payload.parentid[0])).name == "chest"
    assert float(payload.mass[0]) == pytest.approx(0.2)
    assert int(model.geom("gaitopt_payload").contype[0]) == 0  # it touches nothing
    assert "gaitopt_payload" not in base.xml and "_gaitopt_play" not in base.xml


def test_gear_play_is_a_passive_hinge_right_after_each_servos_joint():
    import mujoco

    variant = build_file(
        str(BIG), "", (("arm_servo.backlash_rad", PLAY_RAD), ("leg_servo.backlash_rad", PLAY_RAD))
    )
    model = mujoco.MjModel.from_xml_string(variant.xml)
    for role in read(BIG).joints:
        joint, play = model.joint(role.joint), model.joint(role.joint + "_gaitopt_play")
        assert play.id == joint.id + 1 and play.bodyid == joint.bodyid, role.role
        assert list(play.axis) == list(joint.axis) and list(play.pos) == list(joint.pos)
        assert list(play.range) == pytest.approx([-PLAY_RAD / 2, PLAY_RAD / 2])
    # two joints in one body: the shoulder's pitch, its play, then its roll
    ids = [model.joint(n).id for n in ("l_sho_pitch", "l_sho_pitch_gaitopt_play", "l_sho_roll")]
    assert ids == [ids[0], ids[0] + 1, ids[0] + 2]
    assert model.nu == mujoco.MjModel.from_xml_string(build_file(str(BIG)).xml).nu  # no servo


def test_a_variant_keeps_the_files_digest_and_is_another_robot():
    from gaitopt.definition.robot import robot_variant
    from gaitopt.sim.trial import run_trial

    plain = robot_from_file(str(BIG))
    worn = robot_variant(plain, {"leg_servo.backlash_rad": PLAY_RAD})
    assert (worn.file, worn.sha256, worn.name) == (plain.file, plain.sha256, plain.name)
    assert worn.description().key == (
        ("sha256", plain.sha256),
        ("leg_servo.backlash_rad", PLAY_RAD),
    )
    assert robot_from_dict(worn.as_dict()) == worn
    assert TrialDefinition(robot=worn).identity() != TrialDefinition(robot=plain).identity()
    # the play is walked: a quiet walk differs from the file robot's
    gait = gait_params.scaled_defaults(plain.gait_scale())
    walks = [run_trial(gait, TrialDefinition(robot=r, world=worlds.NONE, d_exp_m=0.3), 0)
             for r in (plain, worn)]  # fmt: skip
    assert walks[0].distance_m != walks[1].distance_m or walks[0].time_s != walks[1].time_s
    with pytest.raises(ValueError, match="leg_servo.kp_nm_per_rad must be above 0"):
        robot_variant(plain, {"leg_servo.kp_nm_per_rad": 0.0})


# --- the gait's ranges scaled to the robot ------------------------------------------


def test_jupps_ranges_are_table_is():
    assert describe().gait_scale().is_reference
    assert NOMINAL.parameters() is gait_params.PARAMETERS
    assert gait_params.scaled_defaults(NOMINAL.gait_scale()) is gait_params.DEFAULTS


def test_time_ranges_scale_with_the_root_of_the_leg_length_and_angles_do_not():
    choice = robot_from_file(str(BIG))
    scale = choice.gait_scale()
    assert scale.time == pytest.approx(math.sqrt(0.38 / 0.26), abs=1e-6)
    assert scale.lateral == pytest.approx((0.055 / 0.38) / (0.045 / 0.26), abs=1e-6)
    table = {p.name: p for p in choice.parameters()}
    jupp = gait_params.PARAMETER_BY_NAME
    assert table["psi"].high == pytest.approx(jupp["psi"].high / scale.time)
    assert table["k_r"].default == pytest.approx(jupp["k_r"].default * scale.time)
    assert table["t_trans"].low == pytest.approx(jupp["t_trans"].low * scale.time)
    assert table["a_shift"].high == pytest.approx(jupp["a_shift"].high * scale.lateral)
    assert table["a_swing"] == jupp["a_swing"] and table["phi_reset"] == jupp["phi_reset"]


def test_params_robot_prints_the_scaled_ranges_and_says_so(capsys):
    assert main(["params", "--robot", str(BIG)]) == 0
    out = capsys.readouterr().out
    assert "ranges scaled to robot kid-big" in out
    psi = next(line for line in out.splitlines() if line.startswith("psi "))
    low = 1.2 / math.sqrt(0.38 / 0.26)
    assert f"[{low:.3g}," in psi


def test_a_step_frequency_only_the_bigger_robot_may_walk(capsys):
    # 1.1 Hz is below Jupp's range and inside the 0.38 m legs' scaled one
    assert main(["walk", "--set", "psi=1.1", "--d-exp", "0.05"]) == 2
    assert "psi" in capsys.readouterr().err
    args = ["walk", "--robot", str(BIG), "--set", "psi=1.1", "--d-exp", "0.05", "--json"]
    assert main(args) == 0


# --- the two test robots walk ----------------------------------------------------------


@pytest.mark.parametrize("path", [BIG, OFFSET], ids=["kid_big", "kid_offset"])
def test_each_test_robot_walks_3_m_with_the_scaled_hand_tuned_gait(path):
    from gaitopt.sim.trial import run_trial

    choice = robot_from_file(str(path))
    gait = gait_params.scaled_defaults(choice.gait_scale())
    definition = TrialDefinition(robot=choice, d_exp_m=3.0)
    outcomes = [run_trial(gait, definition, seed) for seed in range(3)]
    assert [o.reason for o in outcomes] == ["reached"] * 3, outcomes


def test_walk_robot_walks_the_robot_of_the_file(capsys):
    assert main(["walk", "--robot", str(OFFSET), "--d-exp", "0.5", "--no-disturbances"]) == 0
    assert capsys.readouterr().out.startswith("reached: 0.50 m")


def test_an_experiment_on_a_robot_file_stores_it_in_the_run(tmp_path, capsys):
    from gaitopt.experiments.opening import open_store

    shutil.copy(BIG.with_suffix(".xml"), tmp_path)
    shutil.copy(BIG, tmp_path)
    config = tmp_path / "own.toml"
    config.write_text(
        f"""
[[configuration]]
name = "own"
budget_trials = 2
optimizer = {{ method = "random" }}
protocol = {{ episodes = 1, top_k = 1, reevals = 1 }}
[configuration.trial]
d_exp_m = 0.2
time_limit_s = 3.0
[configuration.trial.robot]
file = "{tmp_path / BIG.name}"
"""
    )
    db = tmp_path / "own.sqlite"
    assert main(["experiment", str(config), "--db", str(db), "--workers", "1"]) == 0
    with open_store(db, read_only=True) as store:
        stored = store.run_identity("own")
    robot = stored["trial"]["robot"]
    assert robot["name"] == "kid-big" and robot["sha256"] == read(tmp_path / BIG.name).digest
    capsys.readouterr()
    assert main(["status", "--db", str(db)]) == 0
    assert "robot kid-big (file " in capsys.readouterr().out


def test_robot_on_a_shipped_configuration_is_another_run_of_that_robot(tmp_path, capsys):
    """``--robot FILE`` puts the robot into the configuration's trial: the run is named
    for it, stores the file's digest, and leaves the configuration's Jupp run alone."""
    from gaitopt.experiments.opening import open_store

    shutil.copy(BIG.with_suffix(".xml"), tmp_path)
    shutil.copy(BIG, tmp_path)
    db = tmp_path / "opt.sqlite"
    argv = ["optimize", "--trials", "2", "--db", str(db), "--workers", "1", "--quiet"]
    assert main([*argv, "--robot", str(tmp_path / BIG.name)]) == 0
    with open_store(db, read_only=True) as store:
        names = [r.name for r in store.runs()]
        assert names == ["pgrl2[budget_trials=2,robot=kid-big]"]
        robot = store.run_identity(names[0])["trial"]["robot"]
    assert robot["name"] == "kid-big" and robot["sha256"] == read(tmp_path / BIG.name).digest
    capsys.readouterr()
    assert main(["status", "--db", str(db)]) == 0
    assert "robot kid-big (file " in capsys.readouterr().out


def test_ablation_robot_walks_the_file_robot_and_says_so(capsys):
    assert main(["ablation", "--robot", str(BIG), "--seeds", "1", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("robot kid-big, seeds 0..0")
    assert main(["ablation", "--seeds", "1", "--workers", "1"]) == 0
    jupp = capsys.readouterr().out
    assert jupp.startswith("seeds 0..0") and jupp.splitlines()[3:] != out.splitlines()[3:]


# --- bad input: one line, exit 2, nothing written -----------------------------------


BAD = {
    "a joint the model lacks": (
        _replace('hip_yaw = "l_hip_z"', 'hip_yaw = "l_hip_q"'),
        None,
        "no joint 'l_hip_q'",
    ),
    "a joint of the wrong type": (
        None,
        _replace(
            '<joint name="l_elbow" axis="0 1 0"', '<joint name="l_elbow" type="slide" axis="0 1 0"'
        ),
        "is a slide joint",
    ),
    "a missing side": (
        lambda t: t.split("[joints.right]")[0],
        None,
        "joints.right is missing",
    ),
    "a missing role": (
        _replace('ankle_roll = "l_ankle_x"\n', ""),
        None,
        "joints.left lacks ankle_roll",
    ),
    "duplicate roles": (
        _replace('hip_yaw = "l_hip_z"', 'hip_yaw = "l_hip_x"'),
        None,
        "given two roles",
    ),
    "a model that does not compile": (
        None,
        _replace("</worldbody>", "</worldbod>"),
        "does not compile",
    ),
    "a missing gyro site": (
        _replace('trunk_body = "chest"', 'trunk_body = "chest"\nimu_site = "gyro_board"'),
        None,
        "no site 'gyro_board'",
    ),
    "a trunk the model lacks": (
        _replace('trunk_body = "chest"', 'trunk_body = "torso"'),
        None,
        "no body 'torso'",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_descriptions_are_one_line_and_exit_2(tmp_path, capsys, case):
    edit_toml, edit_xml, words = BAD[case]
    path = _variant(tmp_path, BIG, edit_toml, edit_xml)
    with pytest.raises(RobotFileError, match=words):
        build_file(str(path))
    before = sorted(p.name for p in tmp_path.iterdir())
    for command in (["robot-check", str(path)], ["walk", "--robot", str(path)]):
        assert main(command) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and words in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_a_robot_that_collapses_standing_is_bad_input_and_no_film_is_written(tmp_path, capsys):
    # servos far too weak for 5.35 kg: it folds up
    path = _variant(
        tmp_path, BIG, _replace("[joints]", "[servo]\nstall_torque_nm = 0.3\n\n[joints]")
    )
    film = tmp_path / "walk.mp4"
    assert main(["walk", "--robot", str(path), "--video", str(film)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cannot stand" in err and "sinks" in err
    assert not film.exists()


# --- robot-check's diagnoses ---------------------------------------------------------


def _check(path: Path):
    from gaitopt.sim.robot_check import check

    return check(str(path))


@pytest.mark.parametrize("path", [BIG, OFFSET], ids=["kid_big", "kid_offset"])
def test_the_test_robots_pass_the_check(path, capsys):
    assert main(["robot-check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "nothing looks wrong" in out and "walking 1 m" in out and "reached" in out


def test_a_wrong_knee_sign_is_named(tmp_path):
    path = _variant(
        tmp_path, BIG, _replace('knee = { joint = "l_knee", sign = -1 }', 'knee = "l_knee"')
    )
    report = _check(path)
    assert any(
        p.startswith("joint l_knee (knee_left)") and "flip its sign (sign = -1)" in p
        for p in report.problems
    ), report.problems
    assert any("sinks" in p for p in report.problems)  # and it cannot stand on it
    assert not any("r_knee" in p for p in report.problems)


def test_a_wrong_roll_sign_is_named_and_the_robot_falls_stepping(tmp_path, capsys):
    path = _variant(
        tmp_path,
        BIG,
        _replace('hip_roll = { joint = "r_hip_x", sign = -1 }', 'hip_roll = "r_hip_x"'),
    )
    assert main(["robot-check", str(path)]) == 1
    out = capsys.readouterr().out
    assert "joint r_hip_x (hip_roll_right)" in out and "moves the foot to the left" in out
    assert "falls stepping in place" in out


def test_a_joint_in_the_wrong_role_is_named(tmp_path):
    swap = _replace(
        'hip_roll = "l_hip_x"\nhip_pitch = "l_hip_y"', 'hip_roll = "l_hip_y"\nhip_pitch = "l_hip_x"'
    )
    report = _check(_variant(tmp_path, BIG, swap))
    assert any("joint l_hip_y (hip_roll_left) turns about" in p for p in report.problems)
    assert any("joint l_hip_x (hip_pitch_left) turns about" in p for p in report.problems)


def test_a_misplaced_gyro_is_named(tmp_path):
    on_shin = _replace(
        '<body name="l_shin" pos="0 0 -0.19">',
        '<body name="l_shin" pos="0 0 -0.19">\n<site name="gyro_board"/>',
    )
    path = _variant(
        tmp_path,
        BIG,
        _replace('trunk_body = "chest"', 'trunk_body = "chest"\nimu_site = "gyro_board"'),
        on_shin,
    )
    report = _check(path)
    assert any("moves against the trunk" in p and "l_shin" in p for p in report.problems)


def test_a_turned_gyro_is_named(tmp_path):
    turned = _replace(
        '<site name="imu" pos="0 0 0.12"/>', '<site name="imu" pos="0 0 0.12" euler="0 0 1.5708"/>'
    )
    report = _check(_variant(tmp_path, BIG, None, turned))
    assert any("turned 90 deg from the trunk's axes" in p for p in report.problems)


def test_a_robot_that_tips_is_named(tmp_path):
    nose_heavy = _replace(
        '<geom name="head" type="sphere" size="0.05" pos="0 0 0.33" mass="0.25"/>',
        '<geom name="head" type="sphere" size="0.05" pos="0.25 0 0.33" mass="1.5"/>',
    )
    report = _check(_variant(tmp_path, BIG, None, nose_heavy))
    assert any(p.startswith("it tips over forwards") for p in report.problems), report.problems


def test_legs_of_unequal_length_are_named(tmp_path):
    short = _replace(
        '<body name="r_ankle" pos="0 0 -0.19">', '<body name="r_ankle" pos="0 0 -0.16">'
    )
    report = _check(_variant(tmp_path, BIG, None, short))
    assert any("unequal length: left 380 mm, right 350 mm" in p for p in report.problems)


def test_a_wrong_ankle_offset_is_a_tilted_sole(tmp_path):
    no_offset = _replace(
        'ankle_pitch = { joint = "LAnklePitch", offset_rad = 0.1 }', 'ankle_pitch = "LAnklePitch"'
    )
    report = _check(_variant(tmp_path, OFFSET, no_offset))
    assert any("left sole" in p and "tilted 6 deg" in p for p in report.problems), report.problems


def test_a_quiet_trial_on_the_file_robot_does_not_depend_on_the_seed():
    from gaitopt.sim.trial import run_trial

    choice = robot_from_file(str(OFFSET))
    gait = gait_params.scaled_defaults(choice.gait_scale())
    quiet = TrialDefinition(robot=choice, world=worlds.NONE, d_exp_m=0.3)
    a, b = run_trial(gait, quiet, 1), run_trial(gait, quiet, 2)
    assert a.reason == "reached" and a.time_s == b.time_s and a.distance_m == b.distance_m


def test_the_registry_robot_choice_is_unchanged():
    assert RobotChoice().as_dict() == {"name": "jupp", "overrides": []}


def test_an_experiment_on_a_robot_that_cannot_stand_is_refused_and_writes_nothing(tmp_path, capsys):
    path = _variant(
        tmp_path, BIG, _replace("[joints]", "[servo]\nstall_torque_nm = 0.3\n\n[joints]")
    )
    config = tmp_path / "weak.toml"
    config.write_text(
        '[[configuration]]\nname = "weak"\nbudget_trials = 2\n'
        'optimizer = { method = "random" }\n'
        "protocol = { episodes = 1, top_k = 1, reevals = 1 }\n"
        f'[configuration.trial.robot]\nfile = "{path}"\n'
    )
    db = tmp_path / "weak.sqlite"
    assert main(["experiment", str(config), "--db", str(db), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cannot stand" in err
    assert not db.exists()


def test_the_optimisation_check_keeps_to_300_trials_and_a_good_file(tmp_path, capsys, monkeypatch):
    import importlib.util
    import sys

    from tests.repo_scripts import ROOT

    spec = importlib.util.spec_from_file_location(
        "own_robot_optimise", ROOT / "bench" / "own_robot_optimise.py"
    )
    bench = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "own_robot_optimise", bench)  # its dataclass needs it
    spec.loader.exec_module(bench)
    assert bench.main(["--robot", str(BIG), "--trials", "301"]) == 2
    assert "[1, 300]" in capsys.readouterr().err
    assert bench.main(["--robot", str(tmp_path / "none.toml")]) == 2
    assert "no such robot description" in capsys.readouterr().err


def test_the_robust_objective_draws_a_file_robot_in_proportion_to_it():
    from gaitopt.definition.family import CARRY_OVER, proportions
    from gaitopt.definition.objective import ObjectiveSpec
    from gaitopt.robots import file_fields
    from gaitopt.robots.jupp import overridable_fields

    choice = robot_from_file(str(BIG))
    robust = TrialDefinition(robot=choice, objective=ObjectiveSpec("robust"))
    assert robust.problems() == []
    own, jupp = file_fields(choice.file, choice.sha256), overridable_fields()
    share = proportions(choice.file, choice.sha256)
    mass = choice.description().mass_kg / describe().mass_kg
    assert share["trunk_payload_kg"] == pytest.approx(mass) and mass > 2  # kid-big: 5.35 kg
    stall = "leg_servo.stall_torque_nm"
    assert share[stall] == pytest.approx(own[stall] / jupp[stall])
    assert "leg_servo.backlash_rad" not in share  # an angle: as written
    drawn = [robust.scorer.plan(robust, seed)[0][0] for seed in range(30)]
    for d in drawn:
        assert (d.robot.file, d.robot.sha256) == (choice.file, choice.sha256)
        values = dict(d.robot.overrides)
        for field, low, high in CARRY_OVER.robot:
            k = share.get(field, 1.0)
            assert low * k <= values[field] <= high * k, field
    payloads = [dict(d.robot.overrides)["trunk_payload_kg"] for d in drawn]
    assert max(payloads) > 0.12  # beyond Jupp's range: the robot's share of it
    d.robot.description()  # a drawn variant builds


def test_a_robust_walk_on_a_file_robot_walks_the_drawn_variant():
    from gaitopt.definition.objective import NOMINAL as PAPER
    from gaitopt.definition.objective import ObjectiveSpec
    from gaitopt.sim.trial import run_trial

    choice = robot_from_file(str(BIG))
    robust = TrialDefinition(
        robot=choice, objective=ObjectiveSpec("robust"), d_exp_m=0.3, time_limit_s=6.0
    )
    gait = gait_params.scaled_defaults(choice.gait_scale())
    drawn, seed = robust.scorer.plan(robust, 5)[0]
    walked = run_trial(gait, robust, 5)
    plain = run_trial(gait, drawn.replace(objective=PAPER), seed)
    assert walked.distance_m == plain.distance_m and walked.fitness == plain.fitness
    nominal = run_trial(gait, robust.replace(objective=PAPER), 5)
    assert nominal.time_s != walked.time_s or nominal.distance_m != walked.distance_m


def test_the_film_of_a_file_robot_is_its_trial(tmp_path):
    """A film walks the robot of the definition, not Jupp: the filmed trial is the plain
    one, bit for bit."""
    import json
    import subprocess

    from tests.report.conftest import gaitopt_command, headless_env, need_module

    need_module("imageio_ffmpeg")
    trial = ("--robot", str(OFFSET), "--d-exp", "0.12", "--time-limit", "6", "--no-disturbances")
    out = tmp_path / "kid.mp4"
    runs = []
    for extra in (("--video", str(out), "--size", "320x180", "--fps", "5"), ()):
        done = subprocess.run(
            gaitopt_command("walk", "--json", *trial, *extra),
            capture_output=True,
            text=True,
            timeout=120,
            env=headless_env(),
        )
        assert done.returncode == 0, done.stderr
        runs.append(json.loads(done.stdout))
    filmed, plain = runs
    for key in ("reason", "distance_m", "time_s", "fitness"):
        assert filmed[key] == plain[key], key
    assert filmed["reason"] == "reached" and out.stat().st_size > 0


def test_jupps_servo_targets_are_the_engines_own_list():
    from gaitopt.sim.trial import shared_robot

    targets = [0.1] * 19
    assert shared_robot().servo_targets(targets) is targets  # no copy in Jupp's loop
    kid = shared_robot(robot_from_file(str(BIG)))
    mapped = kid.servo_targets([float(i) for i in range(19)])
    by_name = dict(zip(kid.actuator_names, mapped, strict=True))
    assert by_name["gaitopt_knee_left"] == -float(TARGET_ROLES.index("knee_left"))
    assert by_name["gaitopt_hip_yaw_right"] == float(TARGET_ROLES.index("hip_yaw_right"))
