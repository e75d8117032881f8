"""The physics timestep as a trial setting: steps per control tick, switched per trial."""

import dataclasses

import pytest

from gaitopt import physics
from gaitopt.params import DEFAULTS
from gaitopt.robots import jupp
from gaitopt.sim.robot import SimRobot
from gaitopt.sim.trial import TrialDefinition, run_trial


def _result(outcome):
    return {k: v for k, v in dataclasses.asdict(outcome).items() if k != "wall_s"}


def test_switching_the_timestep_per_trial_is_compiling_the_model_with_it():
    """One compiled model serves every timestep: a trial with the timestep switched at
    run time equals, bit for bit, the trial on a model compiled with that timestep
    (a walk and a fall, at the old 2.008 ms and at a coarse 6.024 ms)."""
    default_robot = SimRobot()
    falling = DEFAULTS.replace(a_swing=0.2, psi=2.4)
    for steps in (physics.LEGACY_PHYSICS_STEPS_PER_TICK, 2):
        compiled = SimRobot(steps_per_tick=steps)
        assert compiled.model.opt.timestep == jupp.physics_timestep_s(steps)
        settings = TrialDefinition(time_limit_s=6.0, physics_steps_per_tick=steps)
        for params, seed in ((DEFAULTS, 0), (falling, 1)):
            switched = run_trial(params, settings, seed, robot=default_robot)
            assert default_robot.model.opt.timestep == jupp.physics_timestep_s(steps)
            assert _result(switched) == _result(run_trial(params, settings, seed, robot=compiled))


def test_the_timestep_changes_the_trial_and_the_tick_stays_jupps():
    robot = SimRobot()
    fine = run_trial(DEFAULTS, TrialDefinition(time_limit_s=4.0, physics_steps_per_tick=6), 0)
    coarse = run_trial(DEFAULTS, TrialDefinition(time_limit_s=4.0), 0, robot=robot)
    assert robot.steps_per_tick == physics.PHYSICS_STEPS_PER_TICK == 3
    assert robot.control_dt_s == pytest.approx(1 / 83.0, rel=1e-8)
    assert fine.time_s == pytest.approx(coarse.time_s, rel=1e-8)  # both time out at 4 s
    assert fine.distance_m != coarse.distance_m


@pytest.mark.parametrize("bad", [0, 25, 2.5, True, "3"])
def test_a_bad_number_of_steps_is_an_invalid_trial_not_a_crash(bad):
    outcome = run_trial(DEFAULTS, TrialDefinition(physics_steps_per_tick=bad), 0)
    assert outcome.reason == "invalid"
    assert "physics_steps_per_tick" in outcome.message


def test_the_robot_and_the_input_checks_allow_the_same_steps():
    """The command line and the TOML check against ``limits``; the robot refuses the same
    numbers (its own bound must be the limits' one)."""
    from gaitopt import limits

    allowed = limits.PHYSICS_STEPS_PER_TICK
    robot = SimRobot()
    for steps in (int(allowed.low), int(allowed.high)):
        robot.set_steps_per_tick(steps)
    for steps in (int(allowed.low) - 1, int(allowed.high) + 1):
        with pytest.raises(ValueError, match="physics_steps_per_tick"):
            robot.set_steps_per_tick(steps)
