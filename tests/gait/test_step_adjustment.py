"""The step adjustment beyond Sec. V: the swing leg goes where the trunk tips."""

from __future__ import annotations

import dataclasses

import pytest

from gaitopt.definition import world as worlds
from gaitopt.definition.trial import TrialDefinition
from gaitopt.gait.engine import FeedbackSwitches, GaitEngine, Sensors
from gaitopt.gait.feedback import RateFilter, step_adjustment
from gaitopt.params import DEFAULTS, PARAMETER_BY_NAME, TABLE_I

LEFT, RIGHT = -1, 1


def test_tipping_forwards_moves_the_swing_leg_forwards_and_stance_not_at_all():
    roll, pitch = step_adjustment(0.0, -0.5, 0.2, 0.1, LEFT, swing_weight=1.0)
    assert pitch == pytest.approx(0.1) and roll == 0.0  # forwards: positive leg pitch
    assert step_adjustment(0.0, -0.5, 0.2, 0.1, LEFT, swing_weight=0.0) == (0.0, 0.0)


def test_tipping_left_moves_the_left_swing_leg_out_and_the_right_one_in():
    left_roll, _ = step_adjustment(0.4, 0.0, 0.2, 0.1, LEFT, swing_weight=1.0)
    right_roll, _ = step_adjustment(0.4, 0.0, 0.2, 0.1, RIGHT, swing_weight=1.0)
    assert left_roll == pytest.approx(0.04) and right_roll == pytest.approx(-0.04)


def test_the_filter_follows_a_step_with_its_time_constant():
    f = RateFilter(0.1)
    for _ in range(100):  # 1 s of 10 ms ticks: ten time constants
        f.update(1.0, -2.0, 0.01)
    assert f.roll_radps == pytest.approx(1.0, abs=1e-3)
    assert f.pitch_radps == pytest.approx(-2.0, abs=2e-3)
    g = RateFilter(0.1)
    g.update(1.0, 0.0, 0.1)  # one time constant in one tick: halfway (first order, discrete)
    assert g.roll_radps == pytest.approx(0.5)


def test_off_or_with_zero_gains_the_gait_is_the_papers_bit_for_bit():
    sensors = [
        Sensors(0.3 * (k % 7 - 3), -0.2 * (k % 5 - 2), 8.0 * (k % 3), 0.0) for k in range(400)
    ]

    def targets(params, step):
        engine = GaitEngine(params, feedback=FeedbackSwitches(step=step))
        return [engine.tick(s, 1 / 83) for s in sensors]

    plain = targets(DEFAULTS, False)
    assert targets(DEFAULTS, True) == plain  # gains 0
    gains = DEFAULTS.replace(k_step_p=0.2, k_step_r=0.1)
    assert targets(gains, False) == plain  # switched off
    assert targets(gains, True) != plain


def test_the_gains_are_parameters_beyond_table_i_that_old_gaits_do_not_list():
    assert len(TABLE_I) == 13
    for name in ("k_step_p", "k_step_r"):
        p = PARAMETER_BY_NAME[name]
        assert p.extension and p.default == 0.0 and p.low == 0.0 < p.high
    assert len(DEFAULTS.as_dict()) == 13  # a gait of Table I's 13 is the dict it was
    assert DEFAULTS.replace(k_step_p=0.1).as_dict()["k_step_p"] == 0.1


def test_in_the_simulation_the_switch_and_the_gains_change_the_walk_only_together():
    from gaitopt.sim.trial import run_trial

    base = TrialDefinition(d_exp_m=100.0, time_limit_s=4.0, world=worlds.NONE)
    gains = DEFAULTS.replace(k_step_p=0.2, k_step_r=0.1)

    def walk(params, step):
        o = run_trial(params, base.replace(step_feedback=step), 0)
        return dataclasses.replace(o, wall_s=0.0)

    plain = walk(DEFAULTS, False)
    assert walk(DEFAULTS, True) == plain and walk(gains, False) == plain
    assert walk(gains, True) != plain
