"""Random search: uniform in the box, or around a start vector where told so."""

from __future__ import annotations

import numpy as np
import pytest

from gaitopt.optim import registry
from gaitopt.optim.base import identity_settings
from gaitopt.optim.random_search import RandomSearch, RandomSearchSettings


def vectors(opt, n):
    """The next ``n`` vectors (three trials each), every trial told fitness 0."""
    asked = opt.ask(n * 3)
    for r in asked:
        opt.tell(r.id, 0.0)
    return np.array([r.x for r in asked][::3])


def test_the_paper_draws_uniform_vectors_and_ignores_the_start():
    plain = RandomSearch(4, seed=2)
    given = registry.create("random", n_dims=4, budget=300, seed=2, x0=np.full(4, 0.5))
    drawn = vectors(plain, 10)
    np.testing.assert_array_equal(drawn, vectors(given, 10))
    np.testing.assert_allclose(drawn, np.random.default_rng(2).uniform(0, 1, (10, 4)))


def test_a_spread_searches_around_the_start_its_first_vector_the_start_itself():
    x0 = np.array([0.3, 0.6, 0.02, 0.5])
    opt = registry.create("random", n_dims=4, budget=300, seed=5, x0=x0, start_spread=0.05)
    first, *rest = vectors(opt, 10)
    np.testing.assert_array_equal(first, x0)
    rest = np.array(rest)
    rng = np.random.default_rng(5)
    expected = np.clip(x0 + rng.normal(0, 0.05, (9, 4)), 0.0, 1.0)
    np.testing.assert_allclose(rest, expected)
    assert np.all(rest >= 0.0) and np.max(np.abs(rest - x0)) < 0.3
    # the start is drawn once, also across batches
    later = vectors(opt, 10)
    assert not np.any(np.all(later == x0, axis=1))


def test_a_spread_needs_a_start_and_a_sane_value():
    with pytest.raises(ValueError, match="x0"):
        RandomSearch(3, seed=0, settings=RandomSearchSettings(start_spread=0.1))
    for bad in (-0.1, float("nan"), True):
        with pytest.raises(ValueError):
            RandomSearchSettings(start_spread=bad)
    assert "start_spread" not in identity_settings(RandomSearchSettings())
