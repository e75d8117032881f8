from __future__ import annotations

import pytest

from gaitopt import params, physics
from gaitopt.experiments import config as cfg


def test_builtin_groups_are_the_papers():
    groups = cfg.builtin_groups()
    assert set(groups) == {
        "fig2",
        "fig3",
        "params",
        "real",
        "real-race-cma",
        "peers",
        "confirm",
        "fair",
        "tuning",
        "robust",
        "successor",
        "successor-1000",
        "successor-ablation",
        "successor-first-step",
        "successor-mirrored",
        "confirm-mirrored",
        "successor-lookahead",
        "confirm-lookahead",
        "successor-wide",
        "successor-clip",
        "successor-short-race",
    }
    fig2 = [c.name for c in groups["fig2"].configurations]
    assert fig2 == ["random", "pgrl", "pgrl1", "pgrl2", "pso1", "pso2", "hand-tuned"]
    fig3 = groups["fig3"].configurations
    assert len(fig3) == 6
    assert sum(c.trial.phase_reset for c in fig3) == 3
    assert {c.optimizer.preset for c in fig3} == {"pgrl", "pgrl-ss", "pgrl-ss-as"}
    sets = {c.name: c.parameter_set for c in groups["params"].configurations}
    assert len(sets) == 12
    assert sets["P1"] == params.P1.names
    for name in ("lambda_footswing", "a_footpitch", "rho_footpitch", "lambda_legspread", "a_arms"):
        assert sets[f"P1+{name}"] == (*params.P1.names, name)
    for name in ("a_shift", "lambda_footpitch", "k_r", "k_p", "phi_reset", "t_trans"):
        assert name not in sets[f"P1-{name}"] and len(sets[f"P1-{name}"]) == 7
    [real] = groups["real"].configurations
    assert real.parameter_set == params.REAL.names and real.trial.d_exp_m == 3.0
    assert real.optimizer.preset == "pgrl2" and real.start == "hand-tuned"
    [race] = groups["real-race-cma"].configurations  # the same robot setting, our optimiser
    for field in ("parameter_set", "start", "trial", "protocol", "seed"):
        assert getattr(race, field) == getattr(real, field), field
    assert race.optimizer.method == "race-cma" and race.optimizer.preset is None
    assert race.budget_trials == 200


def test_race_cma5_runs_under_the_conditions_of_the_group_it_is_read_against():
    groups = cfg.builtin_groups()
    [wide] = groups["successor-wide"].configurations
    against = groups["confirm-lookahead"].configurations
    assert {c.optimizer.preset for c in against} == {"race-cma2", "race-cma4"}
    for field in ("budget_trials", "parameter_set", "trial", "start"):
        assert all(getattr(wide, field) == getattr(c, field) for c in against), field
    assert wide.optimizer.preset == "race-cma5" and wide.protocol.episodes == 20
    assert (wide.protocol.top_k, wide.protocol.reevals) == (10, 10)


def test_race_cma6_runs_under_the_conditions_of_the_runs_it_is_read_against():
    groups = cfg.builtin_groups()
    [clip] = groups["successor-clip"].configurations
    [race_cma2] = groups["successor-1000"].configurations
    [cmaes] = [c for c in groups["peers"].configurations if c.name == "cmaes"]
    assert race_cma2.optimizer.preset == "race-cma2" and cmaes.optimizer.method == "cmaes"
    for field in ("budget_trials", "parameter_set", "trial", "start"):
        assert getattr(clip, field) == getattr(race_cma2, field) == getattr(cmaes, field), field
    assert clip.optimizer.preset == "race-cma6" and clip.protocol.episodes == 20
    assert (clip.protocol.top_k, clip.protocol.reevals) == (10, 10)


def test_race_cma7_runs_under_the_conditions_of_the_runs_it_is_read_against():
    groups = cfg.builtin_groups()
    [short] = groups["successor-short-race"].configurations
    [race_cma5] = groups["successor-wide"].configurations
    race_cma2 = {c.name: c for c in groups["confirm-lookahead"].configurations}[
        "confirm-lookahead-race-cma2-200"
    ]
    assert race_cma2.optimizer.preset == "race-cma2" and race_cma5.optimizer.preset == "race-cma5"
    for field in ("budget_trials", "parameter_set", "trial", "start"):
        assert getattr(short, field) == getattr(race_cma2, field) == getattr(race_cma5, field)
    assert short.optimizer.preset == "race-cma7" and short.protocol.episodes == 20
    assert (short.protocol.top_k, short.protocol.reevals) == (10, 10)
    assert short.budget_trials < 800  # where its race is shorter than race-cma6's


def test_tuning_differs_from_the_peers_race_cma_in_sigma0_only():
    """The tuning group's comparison (bench/race_cma_sigma_gait.py) pools race-cma of
    peers and confirm-race-cma as the default; only sigma0 may differ from them."""
    groups = cfg.builtin_groups()
    [tuned] = groups["tuning"].configurations
    default = {c.name: c for c in groups["peers"].configurations}["race-cma"]
    for field in ("budget_trials", "parameter_set", "trial", "start"):
        assert getattr(tuned, field) == getattr(default, field), field
    assert (tuned.protocol.top_k, tuned.protocol.reevals) == (
        default.protocol.top_k,
        default.protocol.reevals,
    )
    assert tuned.optimizer.method == default.optimizer.method == "race-cma"
    assert tuned.optimizer.settings_dict() == {"sigma0": 0.03}
    assert default.optimizer.settings_dict() == {}


def test_every_builtin_configuration_builds_its_optimizer():
    import importlib.util

    from gaitopt.experiments.engine import check_optimizer

    peers_installed = all(importlib.util.find_spec(m) for m in ("cma", "optuna", "nevergrad"))
    for name, group in cfg.builtin_groups().items():
        if name == "peers" and not peers_installed:
            continue  # the optional extra; its configurations are checked where it is
        for c in group.configurations:
            check_optimizer(c)


def test_peers_run_fig2s_protocol_problem_start_and_seed():
    groups = cfg.builtin_groups()
    fig2 = {c.name: c for c in groups["fig2"].configurations}
    peers = groups["peers"].configurations
    methods = [c.optimizer.method for c in peers]
    assert methods == ["cmaes", "optuna-tpe", "nevergrad", "race-cma", "race-cma"]
    for c in peers:
        for field in ("budget_trials", "parameter_set", "trial", "protocol", "seed", "start"):
            if (c.name, field) == ("race-cma-200", "budget_trials"):
                assert c.budget_trials == 200  # what a team with 200 trials tells it
                continue
            assert getattr(c, field) == getattr(fig2["pgrl2"], field), (c.name, field)
    policy = {c.name: c.optimizer.settings_dict()["samples_per_vector"] for c in peers[:3]}
    assert policy == {"cmaes": 3, "optuna-tpe": 3, "nevergrad-tbpsa": 1}
    assert peers[2].optimizer.settings_dict()["optimizer"] == "TBPSA"


def test_names_are_unique_across_groups():
    names = [c.name for g in cfg.builtin_groups().values() for c in g.configurations]
    assert len(names) == len(set(names))


def test_resolve_single_configuration_and_file(synthetic_toml):
    assert [c.name for c in cfg.resolve("pgrl2").configurations] == ["pgrl2"]
    group = cfg.resolve(str(synthetic_toml))
    assert [c.name for c in group.configurations] == ["syn-pgrl2", "syn-pso2"]
    assert group.configurations[0].protocol == cfg.ProtocolSpec(2, 3, 3)


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "[[configuration]]\nname = 'a'\noptimizer = { method = 'pgrl' }\nbudget = 3",
            "unknown field 'budget'",
        ),
        (
            "[[configuration]]\nname = 'a'\noptimizer = { method = 'pgrl' }\nbudget_trials = 'x'",
            "budget_trials must be an integer",
        ),
        (
            "[[configuration]]\nname = 'a'\noptimizer = { method = 'pgrl' }\n"
            "parameters = { set = 'P1', add = ['nope'] }",
            "unknown parameter 'nope'",
        ),
        ("[[configuration]]\nname = 'a'", "needs an [optimizer] table"),
        (
            "[[configuration]]\nname = 'a'\noptimizer = { method = 'pgrl' }\n"
            "trial = { phase_reset = 1 }",
            "trial.phase_reset must be true or false",
        ),
        *(
            (
                "[[configuration]]\nname = 'a'\noptimizer = { method = 'pgrl' }\n"
                f"trial = {{ physics_steps_per_tick = {bad} }}",
                "trial.physics_steps_per_tick must be a whole number of physics steps",
            )
            for bad in ("0", "25", "2.5", "true", "'3'", "nan")
        ),
        ("this is = = not toml", "not valid TOML"),
        ("description = 'empty'", "defines no [[configuration]]"),
    ],
)
def test_bad_files_are_refused_with_the_field(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(cfg.ConfigError, match=message.replace("[", r"\[").replace("]", r"\]")):
        cfg.load_file(path)


def test_unknown_name_lists_known_ones():
    with pytest.raises(cfg.ConfigError, match="known: .*fig3"):
        cfg.resolve("fig4")


def test_identity_ignores_episodes_and_run_name_shows_overrides():
    base = cfg.resolve("pgrl2").configurations[0]
    more = base.with_overrides(episodes=20)
    assert more.identity_hash() == base.identity_hash()
    short = base.with_overrides(budget_trials=60, seed=3)
    assert short.identity_hash() != base.identity_hash()
    assert cfg.run_name(short, base) == "pgrl2[budget_trials=60,seed=3]"
    assert cfg.run_name(more, base) == "pgrl2"


def test_physics_model_is_part_of_a_simulated_runs_identity_only():
    """A configuration's timestep is in its run identity, so a stored run never
    silently changes model; a synthetic problem and a robot run simulate nothing."""
    import dataclasses

    base = cfg.resolve("pgrl2").configurations[0]
    assert base.trial.physics_steps_per_tick == physics.PHYSICS_STEPS_PER_TICK
    assert base.identity()["trial"]["physics_steps_per_tick"] == physics.PHYSICS_STEPS_PER_TICK
    legacy = dataclasses.replace(
        base, trial=dataclasses.replace(base.trial, physics_steps_per_tick=6)
    )
    assert legacy.identity_hash() != base.identity_hash()
    synthetic = dataclasses.replace(base, problem=cfg.ProblemSpec("sphere", 3))
    assert "physics_steps_per_tick" not in synthetic.identity()["trial"]


def test_a_toml_file_chooses_the_physics_model(tmp_path):
    path = tmp_path / "fine.toml"
    path.write_text(
        "[[configuration]]\nname = 'fine'\noptimizer = { method = 'pgrl' }\n"
        "trial = { physics_steps_per_tick = 6 }\n"
    )
    [c] = cfg.load_file(path).configurations
    assert c.trial.physics_steps_per_tick == 6
    assert c.identity()["trial"]["physics_steps_per_tick"] == 6


OLD_TRIAL = {
    "d_exp_m": 4.5,
    "disturbances": True,
    "extra": [],
    "gyro_feedback": True,
    "phase_reset": True,
}
"""A trial entry as runs stored it before the trial definition (and before the timestep)."""


def test_identities_stored_before_the_setting_are_read_as_the_2ms_model():
    base = cfg.resolve("pgrl2").configurations[0].identity()
    old = {**base, "trial": OLD_TRIAL}
    upgraded = cfg.upgrade_identity(old)
    assert upgraded["trial"] == {**base["trial"], "physics_steps_per_tick": 6}
    assert cfg.upgrade_identity(base) == base
    robot_run = {**old, cfg.LAB_KEY: {"tracker": "manual"}}
    robot_trial = cfg.upgrade_identity(robot_run)["trial"]
    assert not {"physics_steps_per_tick", "robot", "world"} & set(robot_trial)
    assert robot_trial["objective"] == base["trial"]["objective"]
    synthetic = {**old, "problem": {"name": "sphere", "n_dims": 3, "settings": []}}
    assert "physics_steps_per_tick" not in cfg.upgrade_identity(synthetic)["trial"]


def test_identities_stored_before_the_trial_definition_keep_their_meaning():
    """A switch ``disturbances = false`` was the world NONE, ``extra`` held the other
    settings and ``v_max_mps`` was the fitness's: the upgrade says so explicitly."""
    from gaitopt.definition import world

    old = {
        **OLD_TRIAL,
        "disturbances": False,
        "extra": [["time_limit_s", 20.0], ["v_max_mps", 0.4]],
        "physics_steps_per_tick": 3,
    }
    base = cfg.resolve("pgrl2").configurations[0].identity()
    trial = cfg.upgrade_identity({**base, "trial": old})["trial"]
    assert trial["world"] == world.NONE.as_dict()
    assert trial["time_limit_s"] == 20.0
    assert trial["objective"] == {"name": "walk", "settings": [["v_max_mps", 0.4]]}
    assert trial["physics_steps_per_tick"] == 3
    rebuilt = cfg.from_identity({**base, "trial": old})
    assert rebuilt.trial.world == world.NONE and rebuilt.trial.v_max_mps == 0.4


def test_the_command_line_chooses_the_physics_model_as_another_run():
    base = cfg.resolve("pgrl2").configurations[0]
    legacy = base.with_overrides(physics_steps_per_tick=6)
    assert legacy.trial.physics_steps_per_tick == 6
    assert cfg.run_name(legacy, base) == "pgrl2[physics_steps_per_tick=6]"
    assert cfg.run_name(base.with_overrides(physics_steps_per_tick=3), base) == "pgrl2"


def test_the_robust_group_differs_from_the_study_runs_in_the_objective_only():
    """Its arms are compared with the study's race-cma and pgrl2: everything but the
    objective (and the name, hence the seeds) must be theirs."""
    groups = cfg.builtin_groups()
    robust = {c.name: c for c in groups["robust"].configurations}
    study = {
        "race-cma-robust": groups["peers"].get("race-cma"),
        "pgrl2-robust": groups["fig2"].get("pgrl2"),
    }
    assert set(robust) == {*study, "race-cma-robust-step"}
    step = robust["race-cma-robust-step"]
    assert step.trial.step_feedback and step.parameter_set[-2:] == ("k_step_p", "k_step_r")
    assert step.trial.objective == robust["race-cma-robust"].trial.objective
    for name, theirs in study.items():
        ours = robust[name]
        assert ours.trial.objective.name == "robust"
        a, b = ours.identity(), theirs.identity()
        a["trial"].pop("objective"), b["trial"].pop("objective")
        a.pop("name"), b.pop("name")
        assert a == b


def test_the_kid_big_carry_over_arms_differ_in_the_objective_only(monkeypatch):
    """The example's two arms (examples/configs): everything but the objective (and the
    name) alike, on the team's robot, not Jupp."""
    from tests.repo_scripts import ROOT

    monkeypatch.chdir(ROOT)  # the robot's path is relative to the repository's root
    group = cfg.load_file(ROOT / "examples" / "configs" / "kid-big-carry-over.toml")
    arms = {c.name: c for c in group.configurations}
    assert set(arms) == {"kid-race-cma", "kid-race-cma-robust"}
    paper, robust = arms["kid-race-cma"], arms["kid-race-cma-robust"]
    assert paper.trial.objective.name == "walk" and robust.trial.objective.name == "robust"
    assert robust.trial.robot.name == "kid-big" and robust.trial.problems() == []
    a, b = paper.identity(), robust.identity()
    a["trial"].pop("objective"), b["trial"].pop("objective")
    a.pop("name"), b.pop("name")
    assert a == b
