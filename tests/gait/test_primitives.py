import math

import numpy as np
import pytest

from gaitopt.gait import primitives as prim

PHASES = np.linspace(-math.pi, math.pi, 2001, endpoint=False)


def test_swing_is_sine_in_swing_and_linear_in_stance():
    values = np.array([prim.swing(p) for p in PHASES])
    assert values.min() == pytest.approx(-1.0) and values.max() == pytest.approx(1.0, abs=1e-5)
    swing_part = PHASES < 0
    assert np.allclose(values[swing_part], np.sin(PHASES[swing_part] + math.pi / 2))
    stance = values[~swing_part]
    assert np.allclose(np.diff(stance), np.diff(stance)[0])  # constant slope
    assert np.diff(stance)[0] < 0  # returns from front to back
    # continuous everywhere, including touchdown (0) and lift-off (-pi)
    assert np.max(np.abs(np.diff(values))) < 0.01
    assert prim.swing(-math.pi) == pytest.approx(prim.swing(math.pi - 1e-12), abs=1e-9)


def test_shortening_only_during_swing_peaking_mid_swing():
    values = np.array([prim.shortening(p, 0.1) for p in PHASES])
    assert np.all(values[PHASES > 0] == 0.0)
    assert PHASES[np.argmax(values)] == pytest.approx(-math.pi / 2, abs=0.01)
    assert values.max() == pytest.approx(0.1)


def test_loading_in_early_stance():
    values = np.array([prim.loading(p, 0.02) for p in PHASES])
    nonzero = PHASES[values > 0]
    assert nonzero.min() >= 0.0 and nonzero.max() <= math.pi / 2


def test_lateral_shift_moves_swing_leg_outwards():
    assert prim.lateral_shift(-math.pi / 2, 0.05) == pytest.approx(0.05)  # mid swing: out
    assert prim.lateral_shift(math.pi / 2, 0.05) == pytest.approx(-0.05)  # mid stance: in


def test_foot_pitch_terms():
    base = prim.foot_pitch(0.3, 0.0, 0.1, 0.25, 0.0, 0.0, 0.0)
    assert base == 0.0
    assert prim.foot_pitch(0.3, 1.0, 0.1, 0.25, 0.0, 0.0, 0.0) == pytest.approx(0.025)
    assert prim.foot_pitch(0.3, 0.0, 0.1, 0.0, 0.05, 0.0, 0.0) == pytest.approx(0.05)
    osc = [prim.foot_pitch(p, 0.0, 0.0, 0.0, 0.0, 0.02, 0.5) for p in PHASES]
    # twice per cycle (once per step), amplitude a_FootPitch, shifted by rho
    assert max(osc) == pytest.approx(0.02, abs=1e-5)
    assert prim.foot_pitch(-0.25, 0.0, 0.0, 0.0, 0.0, 0.02, 0.5) == pytest.approx(0.02)
    assert prim.foot_pitch(-0.25 + math.pi, 0.0, 0.0, 0.0, 0.0, 0.02, 0.5) == pytest.approx(0.02)


def test_arms_swing_against_the_leg():
    assert prim.arm_swing(1.0, 0.3) == pytest.approx(-0.3)


def test_ramp():
    assert prim.ramp(0.0, 1.0, 2.0) == 0.0
    assert prim.ramp(2.0, 1.0, 2.0) == pytest.approx(0.5)
    assert prim.ramp(5.0, 1.0, 2.0) == 1.0
