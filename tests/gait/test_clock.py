import math

import pytest

from gaitopt.gait.clock import Clock, leg_phase, reset_target_trunk_phase, wrap_angle


def test_wrap_angle_range():
    for x in (-10.0, -math.pi, 0.0, math.pi, 7.0):
        w = wrap_angle(x)
        assert -math.pi <= w < math.pi
        assert math.isclose(math.cos(w), math.cos(x), abs_tol=1e-12)


def test_leg_phases_are_half_a_cycle_apart():
    for phi in (-3.0, -1.0, 0.0, 2.5):
        left, right = leg_phase(phi, -1), leg_phase(phi, 1)
        assert abs(wrap_angle(right - left)) == pytest.approx(math.pi)
        assert wrap_angle(left - phi) == pytest.approx(-math.pi / 2)


def test_clock_advances_at_psi():
    clock = Clock(0.0)
    for _ in range(100):
        clock.advance(0.001, 2.0)
    assert clock.phase_rad == pytest.approx(2 * math.pi * 2.0 * 0.1)


def test_reset_fades_delta_in_linearly_over_t_trans():
    psi, dt, t_trans = 1.0, 0.001, 0.05
    free = Clock(0.5)
    reset = Clock(0.5)
    delta = reset.reset(0.8, t_trans)
    assert delta == pytest.approx(0.3)
    gaps = []
    for _ in range(100):
        free.advance(dt, psi)
        reset.advance(dt, psi)
        gaps.append(wrap_angle(reset.phase_rad - free.phase_rad))
    # phi = phi_old + (t - t_FC) * Delta / T_trans while fading, then Delta
    assert gaps[24] == pytest.approx(0.3 * 25 / 50)
    assert gaps[49] == pytest.approx(0.3)
    assert gaps[99] == pytest.approx(0.3)


def test_reset_takes_the_short_way_round():
    clock = Clock(3.0)
    assert clock.reset(-3.0, 0.1) == pytest.approx(2 * math.pi - 6.0)


def test_reset_targets_of_the_two_legs_differ_by_pi():
    a, b = reset_target_trunk_phase(0.2, -1), reset_target_trunk_phase(0.2, 1)
    assert abs(wrap_angle(a - b)) == pytest.approx(math.pi)
    assert leg_phase(a, -1) == pytest.approx(0.2)
    assert leg_phase(b, 1) == pytest.approx(0.2)
