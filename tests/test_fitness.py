import math

import pytest

from gaitopt.fitness import V_MAX_MPS, fitness


def test_reached_gets_the_bonus():
    # the paper's real robot: 3 m in 11.5 s -> 1.52
    assert fitness(3.0, 11.5, 3.0) == pytest.approx(1.0 + 3.0 / 11.5 / 0.5)
    assert round(fitness(3.0, 11.5, 3.0), 2) == 1.52


def test_fall_scales_speed_by_distance():
    assert fitness(1.5, 10.0, 4.5) == pytest.approx(0.15 / V_MAX_MPS * 1.5 / 4.5)


def test_any_fall_free_trial_beats_any_fall():
    worst_success = fitness(4.5, 1000.0, 4.5)
    best_fall = fitness(4.49, 4.49 / V_MAX_MPS, 4.5)
    assert worst_success > 1.0 > best_fall


def test_boundary_d_equal_d_exp_counts_as_reached():
    assert fitness(4.5, 9.0, 4.5) == pytest.approx(2.0)


@pytest.mark.parametrize("args", [(math.nan, 1.0, 4.5), (1.0, 0.0, 4.5), (-1.0, 1.0, 4.5)])
def test_bad_input(args):
    with pytest.raises(ValueError):
        fitness(*args)
