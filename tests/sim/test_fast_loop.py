"""The optimised trial loop gives bit-identical results to the plain reference loop.

``reference_trial.reference_run_trial`` is the loop as it was before issue 7. Every
case runs both on the same seeds and compares every outcome field (not ``wall_s``)
and, where traced, every per-tick record with ``==``: no tolerance.
"""

import math

import numpy as np
import pytest

from gaitopt.definition import world
from gaitopt.definition.world import World
from gaitopt.params import DEFAULTS
from gaitopt.sim import disturbances
from gaitopt.sim.robot import SimRobot
from gaitopt.sim.trial import TrialDefinition, TrialTrace, run_trial, top_speed
from tests.sim.reference_trial import reference_run_trial

FALLING = DEFAULTS.replace(psi=1.2, a_swing=0.25, a_shift=0.1, k_r=0.0, k_p=0.1)
MANY_PUSHES = World(push_rate_hz=6.0, push_force_max_n=4.0)

CASES = {
    "timeout": (DEFAULTS, TrialDefinition(d_exp_m=100.0, time_limit_s=3.0)),
    "reached": (DEFAULTS, TrialDefinition(d_exp_m=0.25, time_limit_s=8.0)),
    "fell": (FALLING, TrialDefinition(d_exp_m=4.5, time_limit_s=8.0)),
    "no feedback": (
        DEFAULTS,
        TrialDefinition(d_exp_m=100.0, time_limit_s=2.5, gyro_feedback=False, phase_reset=False),
    ),
    "no disturbances": (
        DEFAULTS,
        TrialDefinition(d_exp_m=100.0, time_limit_s=2.5, world=world.NONE),
    ),
    "many overlapping pushes": (
        DEFAULTS,
        TrialDefinition(d_exp_m=100.0, time_limit_s=3.0, world=MANY_PUSHES),
    ),
    "window longer than the trial": (
        DEFAULTS,
        TrialDefinition(d_exp_m=100.0, time_limit_s=1.0, top_speed_window_s=2.0),
    ),
}


def _comparable(outcome):
    return outcome.as_dict() | {"wall_s": 0.0}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("seed", [0, 3])
def test_same_outcome_bit_for_bit_as_the_reference_loop(case, seed):
    params, settings = CASES[case]
    fast = run_trial(params, settings, seed)
    plain = reference_run_trial(params, settings, seed)
    assert _comparable(fast) == _comparable(plain)


def test_the_cases_cover_every_ending():
    reasons = {run_trial(*CASES[c], seed=0).reason for c in ("timeout", "reached", "fell")}
    assert reasons == {"timeout", "reached", "fell"}
    assert run_trial(*CASES["timeout"], seed=0).top_speed_mps > 0.0


def test_same_trace_bit_for_bit():
    params, settings = CASES["many overlapping pushes"]
    fast, plain = TrialTrace(), TrialTrace()
    run_trial(params, settings, 5, trace=fast)
    reference_run_trial(params, settings, 5, trace=plain)
    assert len(fast.time_s) == len(plain.time_s) > 0
    for name in ("time_s", "trunk_phase_rad", "heel_force_n", "omega_radps", "torso_xyz_m"):
        assert getattr(fast, name) == getattr(plain, name), name
    assert fast.contacts == plain.contacts and fast.resets == plain.resets


def test_unstable_and_invalid_as_the_reference():
    robot = DivergingRobot()
    settings = TrialDefinition(d_exp_m=1.0, time_limit_s=5.0, physics_steps_per_tick=6)
    fast = run_trial(DEFAULTS, settings, 0, robot=robot)
    plain = reference_run_trial(DEFAULTS, settings, 0, robot=robot)
    assert fast.reason == "unstable"
    assert _comparable(fast) == _comparable(plain)
    bad = DEFAULTS.replace(psi=math.nan)
    assert _comparable(run_trial(bad, settings, 0)) == _comparable(
        reference_run_trial(bad, settings, 0)
    )


def test_push_schedule_is_push_force_at_every_tick():
    rng = np.random.default_rng(1)
    draw = disturbances.sample(MANY_PUSHES, 19, 10.0, rng)
    tick_s, n_ticks = 1.0 / 83.0, 830
    schedule = disturbances.push_schedule(draw.pushes, tick_s, n_ticks)
    assert schedule  # there are pushes
    for k in range(n_ticks):
        assert schedule.get(k) == disturbances.push_force(draw.pushes, k * tick_s), k


def _running_max(xs, ys, w, window_s):
    best = 0.0
    for k in range(w, len(xs)):
        best = max(best, math.hypot(xs[k] - xs[k - w], ys[k] - ys[k - w]) / window_s)
    return best


def test_top_speed_is_the_running_maximum():
    rng = np.random.default_rng(2)
    for n, w in ((500, 166), (10, 166), (167, 166), (50, 1)):
        xs = np.cumsum(rng.normal(0.002, 0.001, n)).tolist()
        ys = np.cumsum(rng.normal(0.0, 0.001, n)).tolist()
        assert top_speed(xs, ys, w, 2.0) == _running_max(xs, ys, w, 2.0)
    # ties and near-ties: a path that moves the same distance in many windows
    xs = [0.001 * k for k in range(400)]
    ys = [0.0] * 400
    assert top_speed(xs, ys, 100, 1.2) == _running_max(xs, ys, 100, 1.2)
    xs[200] = math.nan
    assert top_speed(xs, ys, 100, 1.2) == _running_max(xs, ys, 100, 1.2)


class DivergingRobot(SimRobot):
    """A robot whose timestep, whatever a trial asks for, is 0.2 s: a hundred times too
    coarse, so the integration diverges."""

    def set_steps_per_tick(self, steps_per_tick: int) -> None:
        super().set_steps_per_tick(steps_per_tick)
        self.model.opt.timestep = 0.2
