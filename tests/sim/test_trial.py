"""One trial: determinism, outcome fields, bad parameters, a short real walk."""

import dataclasses
import math

import pytest

from gaitopt.definition import world
from gaitopt.fitness import fitness
from gaitopt.params import DEFAULTS
from gaitopt.sim.robot import SimRobot
from gaitopt.sim.trial import TrialDefinition, run_trial

SHORT = TrialDefinition(d_exp_m=1.0, time_limit_s=15.0)


def test_default_gait_walks_a_metre():
    outcome = run_trial(DEFAULTS, SHORT, seed=1)
    assert outcome.reached and not outcome.fell and outcome.reason == "reached"
    assert outcome.distance_m >= 1.0
    assert 0.05 < outcome.speed_mps < 0.5
    assert outcome.fitness == pytest.approx(fitness(outcome.distance_m, outcome.time_s, 1.0))
    assert outcome.fitness > 1.0


def test_same_seed_same_result_bit_for_bit():
    a = run_trial(DEFAULTS, SHORT, seed=7)
    b = run_trial(DEFAULTS, SHORT, seed=7)
    assert a.as_dict() | {"wall_s": 0} == b.as_dict() | {"wall_s": 0}


def test_other_seeds_other_results():
    times = {run_trial(DEFAULTS, SHORT, seed=s).time_s for s in range(3)}
    assert len(times) == 3


def test_without_disturbances_the_seed_does_not_matter():
    settings = TrialDefinition(d_exp_m=0.5, time_limit_s=10.0, world=world.NONE)
    a = run_trial(DEFAULTS, settings, seed=1)
    b = run_trial(DEFAULTS, settings, seed=2)
    assert a.time_s == b.time_s and a.distance_m == b.distance_m


def test_a_gait_that_cannot_walk_falls_with_a_reason():
    # far too fast and too wide: it falls within seconds
    params = DEFAULTS.replace(psi=1.2, a_swing=0.25, a_shift=0.1, k_r=0.0, k_p=0.1)
    outcome = run_trial(params, SHORT, seed=0)
    assert outcome.fell and outcome.reason == "fell"
    assert outcome.fitness < 1.0
    assert outcome.time_s < SHORT.time_limit_s


def test_invalid_parameters_are_a_result_not_a_crash():
    outcome = run_trial(DEFAULTS.replace(psi=math.nan), SHORT, seed=0)
    assert outcome.reason == "invalid" and "psi" in outcome.message
    outcome = run_trial(DEFAULTS.replace(k_r=5.0), SHORT, seed=0)
    assert outcome.reason == "invalid" and "outside" in outcome.message


def test_timeout():
    outcome = run_trial(DEFAULTS, TrialDefinition(d_exp_m=100.0, time_limit_s=3.0), seed=0)
    assert outcome.reason == "timeout" and not outcome.reached and not outcome.fell
    assert outcome.time_s == pytest.approx(3.0, abs=0.02)


def test_a_simulation_that_blows_up_ends_with_reason_unstable():

    robot = DivergingRobot()
    six_steps = dataclasses.replace(SHORT, physics_steps_per_tick=6)  # 1.2 s per tick
    outcome = run_trial(DEFAULTS, six_steps, seed=0, robot=robot)
    assert outcome.reason == "unstable"
    assert "unstable" in outcome.message
    assert outcome.fitness == 0.0 and not outcome.reached


class DivergingRobot(SimRobot):
    """A robot whose timestep, whatever a trial asks for, is 0.2 s: a hundred times too
    coarse, so the integration diverges."""

    def set_steps_per_tick(self, steps_per_tick: int) -> None:
        super().set_steps_per_tick(steps_per_tick)
        self.model.opt.timestep = 0.2
