"""The factory the experiment engine calls: names, presets, settings, errors."""

from __future__ import annotations

import numpy as np
import pytest

from gaitopt.optim import registry
from gaitopt.optim.pgrl import PGRL
from gaitopt.optim.pso import PSO


def test_methods_and_presets_listed():
    assert registry.methods() == [
        "pgrl",
        "pso",
        "race-cma",
        "random",
        "cmaes",
        "optuna-tpe",
        "optuna-gp",
        "nevergrad",
    ]
    assert set(registry.presets("pgrl")) >= {"pgrl", "pgrl1", "pgrl2", "pgrl-ss", "pgrl-ss-as"}
    assert registry.presets("pso") == ["pso1", "pso2"]
    assert registry.presets()["random"] == []


def test_create_applies_preset_and_overrides():
    opt = registry.create("pgrl", n_dims=4, budget=500, seed=1, preset="pgrl1", eta_min=0.2, B=6)
    assert isinstance(opt, PGRL)
    assert (opt.settings.eta_min, opt.settings.B, opt.settings.g) == (0.2, 6, 100)
    assert opt.budget == 500
    pso = registry.create("pso", n_dims=4, budget=500, seed=1, preset="pso1")
    assert isinstance(pso, PSO) and pso.settings.J == 10
    assert registry.create("pso", n_dims=4, budget=5, seed=1).settings.J == 20  # default pso2


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(method="bogus"), "unknown method 'bogus'; known: pgrl, pso"),
        (
            dict(method="pgrl", preset="pso1"),
            "unknown preset 'pso1' for method 'pgrl'; known: pgrl",
        ),
        (dict(method="random", preset="x"), "known: none"),
        (dict(method="pso", c3=1.0), "unknown setting.*c3.*known: J, w, c1, c2, tau"),
        (dict(method="pgrl", n_dims=0), "n_dims"),
        (dict(method="pgrl", budget=0), "budget"),
        (dict(method="pgrl", seed=-1), "seed"),
        (dict(method="pgrl", x0=np.full(3, 0.5)), "shape"),
        (dict(method="pgrl", x0=np.full(4, 1.5)), r"\[0, 1\]"),
        (dict(method="pgrl", x0=np.full(4, np.nan)), "finite"),
        (dict(method="pso", w=float("nan")), "finite"),
    ],
)
def test_bad_input_raises_value_error(kwargs, match):
    args = dict(n_dims=4, budget=100, seed=0) | kwargs
    method = args.pop("method")
    with pytest.raises(ValueError, match=match):
        registry.create(method, **args)


def test_pgrl_starts_from_x0():
    x0 = np.array([0.1, 0.9, 0.3])
    opt = registry.create("pgrl", n_dims=3, budget=100, seed=0, x0=x0)
    np.testing.assert_array_equal(opt.x_pi, x0)
    x0[0] = 0.5  # the optimiser holds its own copy
    assert opt.x_pi[0] == 0.1


@pytest.mark.parametrize("method", registry.methods())
def test_a_method_has_its_own_output_exactly_where_it_is_not_its_recommendation(method):
    from gaitopt.optim.base import own_recommendation
    from gaitopt.optim.peers import MissingExtraError

    try:
        opt = registry.create(method, n_dims=3, budget=30, seed=1, x0=np.full(3, 0.5))
    except MissingExtraError:
        pytest.skip(f"{method}: its extra is not installed")
    assert hasattr(opt, "own_recommendation") == (not registry.own_is_recommend(method))
    assert method in registry.OWN_RULES
    if registry.own_is_recommend(method):
        assert own_recommendation(opt).x.tolist() == opt.recommend().x.tolist()
