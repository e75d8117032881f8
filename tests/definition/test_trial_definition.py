"""The trial definition: robot, world and objective as data, from the TOML to the physics."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitopt.cli import main
from gaitopt.definition import objective as objectives
from gaitopt.definition import world as worlds
from gaitopt.definition.robot import RobotChoice
from gaitopt.definition.table import definition_from_table
from gaitopt.definition.trial import TrialDefinition, changes
from gaitopt.experiments import config as cfg
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.store import StoreError

HEAVY_PUSHED = """
[[configuration]]
name = "heavy"
budget_trials = 2
optimizer = {{ method = "random" }}
protocol = {{ episodes = 1, top_k = 1, reevals = 1 }}
[configuration.trial]
d_exp_m = 0.2
time_limit_s = 3.0
[configuration.trial.robot]
name = "jupp"
trunk_payload_kg = {payload}
[configuration.trial.world]
push_force_max_n = 3.0
push_rate_hz = 0.5
[configuration.trial.objective]
name = "walk"
v_max_mps = 0.4
"""


def _config(tmp_path, payload: float = 0.1, name: str = "heavy.toml") -> cfg.Configuration:
    path = tmp_path / name
    path.write_text(HEAVY_PUSHED.format(payload=payload))
    return cfg.load_file(path).configurations[0]


def test_a_configuration_sets_the_robot_world_and_objective_and_its_identity_shows_them(tmp_path):
    config = _config(tmp_path)
    assert config.trial.robot == RobotChoice("jupp", (("trunk_payload_kg", 0.1),))
    assert config.trial.world.push_force_max_n == 3.0 and config.trial.world.push_rate_hz == 0.5
    assert config.trial.world.friction_range == worlds.NOMINAL.friction_range  # the rest nominal
    assert config.trial.v_max_mps == 0.4
    trial = config.identity()["trial"]
    assert trial["robot"] == {"name": "jupp", "overrides": [["trunk_payload_kg", 0.1]]}
    assert trial["world"]["push_force_max_n"] == 3.0
    assert trial["objective"] == {"name": "walk", "settings": [["v_max_mps", 0.4]]}
    assert cfg.from_identity(config.identity()) == config  # the identity rebuilds it


def test_an_experiment_stores_the_definition_and_status_names_it(tmp_path, capsys):
    path = tmp_path / "heavy.toml"
    path.write_text(HEAVY_PUSHED.format(payload=0.1))
    db = tmp_path / "h.sqlite"
    assert main(["experiment", str(path), "--db", str(db), "--workers", "1"]) == 0
    with open_store(db, read_only=True) as store:
        stored = store.run_identity("heavy")
    assert stored["trial"]["robot"]["overrides"] == [["trunk_payload_kg", 0.1]]
    assert stored["trial"]["world"]["push_force_max_n"] == 3.0
    capsys.readouterr()
    assert main(["status", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    line = next(line for line in out.splitlines() if line.startswith("trial of heavy:"))
    assert "robot jupp: trunk_payload_kg 0.1" in line
    assert "push_force_max_n 3 (1.5)" in line and "push_rate_hz 0.5 (0.25)" in line
    assert "objective walk: v_max_mps 0.4" in line


def test_two_configurations_that_differ_only_in_the_payload_are_two_runs(tmp_path):
    light, heavy = _config(tmp_path, 0.0, "a.toml"), _config(tmp_path, 0.1, "b.toml")
    assert light.identity_hash() != heavy.identity_hash()
    with open_store(tmp_path / "s.sqlite") as store:
        store.register_run("heavy", "heavy", "test", light.identity(), light.identity_hash(), 1)
        with pytest.raises(StoreError, match="trial.robot.overrides"):
            store.check_run("heavy", heavy.identity(), heavy.identity_hash())


def test_the_payload_reaches_the_physics():
    from gaitopt.params import DEFAULTS
    from gaitopt.sim.trial import run_trial, shared_robot

    choice = RobotChoice("jupp", (("trunk_payload_kg", 0.25),))
    plain, heavy = shared_robot(), shared_robot(choice)
    assert heavy.mass_kg == pytest.approx(plain.mass_kg + 0.25)
    base = TrialDefinition(world=worlds.NONE, d_exp_m=100.0, time_limit_s=4.0)
    a = run_trial(DEFAULTS, base, 0)
    b = run_trial(DEFAULTS, base.replace(robot=choice), 0)
    assert a.distance_m != b.distance_m


def test_the_world_sizes_reach_the_draw():
    from gaitopt.sim import disturbances

    strong = dataclasses.replace(worlds.NOMINAL, push_force_max_n=3.0, push_rate_hz=5.0)
    rng = np.random.default_rng(1)
    pushes = disturbances.sample(strong, 19, 60.0, rng).pushes
    sizes = [math.hypot(*p.force_n[:2]) for p in pushes]
    assert len(pushes) > 100 and max(sizes) > 2.5 and max(sizes) <= 3.0
    nominal = disturbances.sample(worlds.NOMINAL, 19, 60.0, np.random.default_rng(1)).pushes
    assert max(math.hypot(*p.force_n[:2]) for p in nominal) <= 1.5


def test_the_walk_is_what_happened_and_the_objective_scores_it():
    from gaitopt.fitness import fitness
    from gaitopt.params import DEFAULTS
    from gaitopt.sim.trial import run_trial, simulate_walk

    definition = TrialDefinition(
        d_exp_m=0.3,
        time_limit_s=8.0,
        objective=objectives.ObjectiveSpec("walk", (("v_max_mps", 0.4),)),
    )
    walk = simulate_walk(DEFAULTS, definition, 2)
    scored = run_trial(DEFAULTS, definition, 2)
    assert walk.fitness == 0.0 and walk.reached
    assert scored.fitness == fitness(walk.distance_m, walk.time_s, 0.3, 0.4)
    assert dataclasses.replace(scored, fitness=0.0, wall_s=0.0) == dataclasses.replace(
        walk, wall_s=0.0
    )


@pytest.mark.parametrize(
    ("table", "message"),
    [
        (
            {"world": {"friction_range": [0.9, 0.5]}},
            "trial.world: friction_range: low 0.9 is above",
        ),
        ({"world": {"friction_range": [0.0, 0.5]}}, "friction_range must be above 0"),
        ({"world": {"push_force_max_n": -1.0}}, "push_force_max_n must not be negative"),
        ({"world": {"push_force_max_n": float("nan")}}, "push_force_max_n must be finite"),
        ({"world": {"pushes": 1.0}}, "unknown field 'pushes'"),
        ({"robot": {"trunk_payload_kg": -0.1}}, "trunk_payload_kg must be a finite number >= 0"),
        ({"robot": {"floor_friction": 0.5}}, "the floor is the world's"),
        ({"robot": {"knee_length_m": 0.1}}, "robot jupp has no field 'knee_length_m'"),
        ({"robot": {"name": "nao"}}, "unknown robot 'nao'; known: jupp"),
        (
            {"robot": {"leg_servo.stall_torque_nm": 0.0}},
            "leg_servo.stall_torque_nm must be above 0",
        ),
        ({"objective": {"name": "speed"}}, "unknown objective 'speed'; known: walk"),
        ({"objective": {"v_max": 0.4}}, "has no setting 'v_max'; known: v_max_mps"),
        ({"objective": {"v_max_mps": 0.0}}, "v_max_mps must be in (0, 10]"),
        ({"disturbances": False, "world": {"push_rate_hz": 1.0}}, "give either it or"),
        ({"time_limit_s": 0.0}, "trial.time_limit_s must be in (0, 600]"),
        ({"fall_height_fraction": 1.5}, "trial.fall_height_fraction must be below 1"),
        ({"gyro_feedback": 1}, "trial.gyro_feedback must be true or false"),
    ],
)
def test_bad_definitions_are_refused_naming_the_field(table, message):
    with pytest.raises(ValueError) as refused:
        definition_from_table(table)
    assert message in str(refused.value)


def test_a_bad_definition_in_a_file_is_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(HEAVY_PUSHED.format(payload=-1))
    db = tmp_path / "bad.sqlite"
    assert main(["experiment", str(path), "--db", str(db)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "trunk_payload_kg must be a finite number >= 0" in err[0]
    assert not db.exists()


def test_disturbances_false_is_the_world_without_any():
    assert definition_from_table({"disturbances": False}).world == worlds.NONE
    assert not definition_from_table({"disturbances": False}).disturbances
    assert definition_from_table({}).world == worlds.NOMINAL


def test_changes_name_what_differs_from_the_default_trial():
    assert changes(TrialDefinition().identity()) == []
    text = changes(TrialDefinition(d_exp_m=3.0, world=worlds.NONE).identity())
    assert text == ["no disturbances", "d_exp_m 3 (4.5)"]
