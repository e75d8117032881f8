"""The floor tilt disturbance acts: as gravity tilted against a level floor.

MuJoCo computes a world-body geom's pose when the model is compiled, so rotating the
floor geom at run time changed nothing (it did so until issue 11's model).
"""

import dataclasses
import math

import numpy as np

from gaitopt import physics
from gaitopt.definition.world import World
from gaitopt.params import DEFAULTS
from gaitopt.sim import disturbances as dist
from gaitopt.sim.robot import SimRobot
from gaitopt.sim.trial import TrialDefinition, run_trial

STANDING = DEFAULTS.replace(a_swing=0.0)
NO_DISTURBANCE = World().scaled(0.0)


def test_tilted_gravity_keeps_its_size_and_leans_by_the_tilt():
    g = np.array([0.0, 0.0, -9.81])
    for tilt, direction in ((math.radians(0.6), 0.3), (math.radians(20.0), -2.0)):
        axis = (-math.sin(direction), math.cos(direction))
        tilted = np.array(dist.tilted_gravity(g, tilt, axis))
        assert np.isclose(np.linalg.norm(tilted), 9.81, rtol=1e-12)
        assert math.isclose(math.acos(-tilted[2] / 9.81), tilt, rel_tol=1e-9)
        assert abs(tilted[0] * axis[0] + tilted[1] * axis[1]) < 1e-12  # no part along the axis


def test_a_steep_floor_makes_the_standing_robot_fall_and_a_level_one_does_not():
    steep = dataclasses.replace(NO_DISTURBANCE, floor_tilt_max_rad=math.radians(20.0))
    level = run_trial(STANDING, TrialDefinition(world=NO_DISTURBANCE, time_limit_s=4.0), 3)
    tilted = run_trial(STANDING, TrialDefinition(world=steep, time_limit_s=4.0), 3)
    assert level.reason == "timeout"
    assert tilted.reason == "fell"


def test_the_trial_restores_gravity_and_the_legacy_model_keeps_its_inert_tilt():
    robot = SimRobot()
    steep = dataclasses.replace(NO_DISTURBANCE, floor_tilt_max_rad=math.radians(20.0))
    run_trial(STANDING, TrialDefinition(world=steep, time_limit_s=1.0), 3, robot=robot)
    assert np.array_equal(robot.model.opt.gravity, robot.nominal_gravity)
    legacy = TrialDefinition(
        world=steep,
        time_limit_s=4.0,
        physics_steps_per_tick=physics.LEGACY_PHYSICS_STEPS_PER_TICK,
    )
    # the 2.008 ms model of stored runs: its floor rotation never reached the physics
    assert run_trial(STANDING, legacy, 3, robot=robot).reason == "timeout"
