"""The peer adapters (optional extra ``[peers]``): budget, determinism, resume by replay."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from gaitopt.optim import registry
from gaitopt.optim.base import run
from gaitopt.optim.peers import MissingExtraError

# (method, python module it needs, trials for the checks: GP is slow)
PEERS = [("cmaes", "cma", 90), ("optuna-tpe", "optuna", 60), ("nevergrad", "nevergrad", 60)]


def _make(method, seed, x0=None, **settings):
    return registry.create(method, n_dims=4, budget=90, seed=seed, x0=x0, **settings)


def _check_peer(method, trials, drive, cliff4, **settings):
    x0 = cliff4.x_init
    result = run(_make(method, 1, x0, **settings), cliff4, trials)
    assert result.n_trials == trials
    rec = result.recommendation
    assert rec.x.shape == (4,) and np.all((rec.x >= 0) & (rec.x <= 1))
    # same seed, same requests; another seed, others
    a = drive(_make(method, 2, x0, **settings), cliff4, trials)
    b = drive(_make(method, 2, x0, **settings), cliff4, trials)
    c = drive(_make(method, 3, x0, **settings), cliff4, trials)
    assert a == b and a != c
    # every vector is sampled three times in a row
    assert all(a[k][1] == a[k + 1][1] == a[k + 2][1] for k in range(0, trials - 2, 3))
    if method.startswith("optuna"):  # x0 is the first enqueued trial
        assert a[0][1] == tuple(x0.tolist())
    # resume by replay: cut mid-batch, JSON round trip, continue
    opt = _make(method, 2, x0, **settings)
    first = drive(opt, cliff4, trials // 2 + 1)
    state = json.loads(json.dumps(opt.state_dict()))
    restored = _make(method, 77, None, **settings)
    restored.load_state_dict(state)
    rest = drive(restored, cliff4, trials - len(first), start=len(first))
    assert first + rest == a


@pytest.fixture
def cliff4():
    from gaitopt.optim.problems import make_problem

    return make_problem("cliff", 4)


@pytest.mark.parametrize(("method", "module", "trials"), PEERS)
def test_peer_adapter(method, module, trials, drive, cliff4):
    pytest.importorskip(module)
    _check_peer(method, trials, drive, cliff4)


@pytest.mark.parametrize(("method", "module", "trials"), PEERS)
def test_peers_take_the_engines_64_bit_seeds(method, module, trials, drive, cliff4):
    """The engine's optimiser seeds use 64 bits; Optuna's samplers take 32 (issue 12)."""
    pytest.importorskip(module)
    big = 2**63 + 12345
    a = drive(_make(method, big, cliff4.x_init), cliff4, 12)
    assert a == drive(_make(method, big, cliff4.x_init), cliff4, 12)
    assert len(a) == 12


def test_single_samples_per_vector(drive, cliff4):
    """samples_per_vector = 1 (the peers group's TBPSA): one trial per vector."""
    pytest.importorskip("nevergrad")
    a = drive(
        _make("nevergrad", 4, cliff4.x_init, optimizer="TBPSA", samples_per_vector=1), cliff4, 30
    )
    assert len({x for _, x, _ in a}) == 30


def test_optuna_gp_adapter(drive, cliff4):
    pytest.importorskip("optuna")
    pytest.importorskip("torch")
    _check_peer("optuna-gp", 18, drive, cliff4, n_startup_trials=3)


def test_cma_leaves_numpy_global_state_alone(cliff4):
    pytest.importorskip("cma")
    before = np.random.get_state()[1].copy()  # noqa: NPY002 - checking the global state
    run(_make("cmaes", 0), cliff4, 60)
    assert np.array_equal(np.random.get_state()[1], before)  # noqa: NPY002


def test_cmaes_recommends_its_mean_and_improves(cliff4):
    pytest.importorskip("cma")
    opt = registry.create("cmaes", n_dims=4, budget=600, seed=0, x0=cliff4.x_init)
    result = run(opt, cliff4, 600)
    np.testing.assert_allclose(result.recommendation.x, np.clip(opt._es.result.xfavorite, 0, 1))
    assert cliff4.value(result.recommendation.x) > cliff4.value(cliff4.x_init)


def test_missing_extra_names_it(monkeypatch):
    for module in ("cma", "optuna", "nevergrad"):
        monkeypatch.setitem(sys.modules, module, None)  # makes "import module" fail
    for method in ("cmaes", "optuna-tpe", "nevergrad"):
        with pytest.raises(MissingExtraError, match=r"pip install 'gaitopt\[peers\]'"):
            registry.create(method, n_dims=3, budget=10, seed=0)


def test_unknown_nevergrad_optimizer():
    pytest.importorskip("nevergrad")
    with pytest.raises(ValueError, match="unknown nevergrad optimizer 'NoSuchOpt'; known: "):
        registry.create("nevergrad", n_dims=3, budget=10, seed=0, optimizer="NoSuchOpt")
    with pytest.raises(ValueError, match=r"'tbpsa' \(did you mean 'TBPSA'\?\)"):
        registry.create("nevergrad", n_dims=3, budget=10, seed=0, optimizer="tbpsa")


def test_core_import_does_not_load_peer_libraries():
    import subprocess

    code = (
        "import sys, gaitopt.optim, gaitopt.cli; "
        "peers = {'cma', 'optuna', 'nevergrad', 'torch'}; "
        "print(sorted({m.split('.')[0] for m in sys.modules} & peers))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
