"""The synthetic problems: known optima, and noisy trials whose mean is the noise-free value."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from gaitopt.optim.problems import Cliff, make_problem, problem_names


def test_known_optima():
    assert make_problem("sphere", 5).value(make_problem("sphere", 5).optimum) == 0.0
    assert make_problem("rosenbrock", 5).value(np.full(5, 0.75)) == pytest.approx(0.0)
    r = make_problem("rastrigin", 5)
    assert r.value(r.optimum) == pytest.approx(0.0)
    assert r.value(r.optimum + 0.05) < -10
    p = make_problem("plateau", 5)
    assert p.value(p.optimum) == 1.0


@pytest.mark.parametrize("name", problem_names())
def test_noisy_mean_is_noise_free_value(name):
    prob = make_problem(name, 8)
    rng = np.random.default_rng(0)
    for x in (prob.x_init, rng.uniform(size=8)):
        samples = np.array([prob(x, rng) for _ in range(4000)])
        sd = max(samples.std(), 1e-12)
        assert abs(samples.mean() - prob.value(x)) < 4 * sd / np.sqrt(4000) + 1e-12
    assert pickle.loads(pickle.dumps(prob)) == prob


def test_noise_free_variants_are_deterministic():
    for name in ("sphere", "rosenbrock", "rastrigin"):
        prob = make_problem(name, 4)
        x = np.full(4, 0.3)
        assert (
            prob(x, np.random.default_rng(1)) == prob(x, np.random.default_rng(2)) == prob.value(x)
        )


def test_cliff_shape():
    c = Cliff(8)
    d = c.direction
    on = c.value(c.x_init + 0.4 * d)
    assert 1.0 < c.value(c.x_init) < on  # walking, faster towards the cliff
    assert c.value(c.x_init + 0.6 * d) < 1.0  # beyond the edge: the fall band
    rng = np.random.default_rng(0)
    falls = [c(c.x_init + 0.7 * d, rng) for _ in range(200)]
    assert max(falls) < 1.0  # falling trials stay in the low band
    uniform = rng.uniform(size=(2000, 8))
    assert np.mean([c.value(x) > 1.0 for x in uniform]) < 0.05  # random gaits fall


def test_unknown_problem():
    with pytest.raises(ValueError, match="unknown problem 'nope'; known: cliff"):
        make_problem("nope", 3)
    with pytest.raises(ValueError, match="n_dims"):
        make_problem("sphere", 0)
