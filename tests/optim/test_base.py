"""The protocol's guarantees for every optimiser of ours: budget, determinism, resume."""

from __future__ import annotations

import json
import math
import zlib
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from gaitopt.optim import Optimizer, registry
from gaitopt.optim.base import Archive, run
from gaitopt.optim.problems import make_problem

OURS = [
    ("pgrl", "pgrl"),
    ("pgrl", "pgrl1"),
    ("pgrl", "pgrl2"),
    ("pgrl", "pgrl-ss"),
    ("pgrl", "pgrl-as"),
    ("pso", "pso1"),
    ("pso", "pso2"),
    ("random", None),
    ("race-cma", "race-cma"),
    ("race-cma", "race-cma-plain"),
    ("race-cma", "race-cma-norace"),
    ("race-cma", "race-cma2"),
    ("race-cma", "race-cma3"),
    ("race-cma", "race-cma4"),
    ("race-cma", "race-cma5"),
    ("race-cma", "race-cma6"),
    ("race-cma", "race-cma7"),
    ("race-cma", "race-cma3 step_size=tpa"),  # a preset and settings over it
]


def make(method, preset, seed=0, budget=1000, n_dims=8):
    """``preset`` may name settings after it: ``"PRESET KEY=VALUE ..."`` (string values)."""
    x0 = make_problem("cliff", n_dims).x_init
    name, *pairs = (preset or "").split() or [None]
    settings = dict(pair.split("=", 1) for pair in pairs)
    return registry.create(
        method, n_dims=n_dims, budget=budget, seed=seed, x0=x0, preset=name, **settings
    )


@pytest.mark.parametrize(("method", "preset"), OURS)
def test_budget_ends_exactly(method, preset, cliff8):
    opt = make(method, preset)
    assert isinstance(opt, Optimizer)
    result = run(opt, cliff8, 1000)
    assert result.n_trials == 1000 and opt.n_told == 1000 and not result.stopped_early
    assert [t.index for t in result.trials] == list(range(1000))
    rec = result.recommendation
    assert rec.x.shape == (8,) and np.all((rec.x >= 0) & (rec.x <= 1))
    # without its final race, race-cma's means have one trial each
    least = 1 if preset == "race-cma-norace" else 3
    assert rec.n_samples >= least and math.isfinite(rec.mean_value)


@pytest.mark.parametrize("budget", [1, 7, 31, 999])
def test_odd_budgets(budget, cliff8):
    for method, preset in [
        ("pgrl", "pgrl2"),
        ("pso", "pso1"),
        ("pgrl", "pgrl"),
        ("race-cma", None),
    ]:
        assert run(make(method, preset), cliff8, budget).n_trials == budget


def test_partial_asks_do_not_change_the_sequence(cliff8, drive):
    """Asking for fewer trials than wanted returns the front; the rest comes next."""
    for method, preset in OURS:
        full = drive(make(method, preset, seed=5), cliff8, 300)
        cut = drive(make(method, preset, seed=5), cliff8, 300, sizes=np.random.default_rng(1))
        assert full == cut, method


@pytest.mark.parametrize(("method", "preset"), OURS)
def test_same_seed_same_requests_other_seed_differs(method, preset, cliff8, drive):
    a = drive(make(method, preset, seed=3), cliff8, 200)
    b = drive(make(method, preset, seed=3), cliff8, 200)
    c = drive(make(method, preset, seed=4), cliff8, 200)
    assert a == b
    assert a != c


@pytest.mark.parametrize(("method", "preset"), OURS)
def test_save_json_restore_continue(method, preset, cliff8, drive):
    """Interrupted at a random point (maybe mid-batch), saved to JSON, restored: same run."""
    # a fixed seed per case (str hash() differs per process: PYTHONHASHSEED)
    rng = np.random.default_rng(zlib.crc32(f"{method}-{preset}".encode()))
    whole = drive(make(method, preset, seed=11), cliff8, 600, sizes=np.random.default_rng(2))
    for _ in range(3):
        cut = int(rng.integers(1, 599))
        opt = make(method, preset, seed=11)
        first = drive(opt, cliff8, cut, sizes=np.random.default_rng(2))
        # leave a batch half told, to save with pending requests
        # within the 600 trials compared (cut <= 598 leaves at least 2)
        pending = opt.ask(int(rng.integers(1, min(20, 600 - cut + 1))))
        told = pending[: len(pending) // 2]
        log = list(first)
        k = cut
        for r in told:
            v = cliff8(r.x, np.random.default_rng(np.random.SeedSequence([0, k])))
            opt.tell(r.id, v)
            log.append((r.id, tuple(r.x.tolist()), v))
            k += 1
        state = json.loads(json.dumps(opt.state_dict()))
        restored = make(method, preset, seed=999)  # the seed must come from the state
        restored.load_state_dict(state)
        assert [r.id for r in restored.pending_requests] == [r.id for r in pending[len(told) :]]
        for r in restored.pending_requests:
            v = cliff8(r.x, np.random.default_rng(np.random.SeedSequence([0, k])))
            restored.tell(r.id, v)
            log.append((r.id, tuple(r.x.tolist()), v))
            k += 1
        log += drive(restored, cliff8, 600 - len(log), start=len(log))
        # batch cuts differ after the resume, which must not matter
        assert log == whole


def test_ask_before_all_told_is_refused():
    opt = make("pgrl", "pgrl2")
    reqs = opt.ask(5)
    opt.tell(reqs[0].id, 1.0)
    with pytest.raises(RuntimeError, match="not told"):
        opt.ask(5)


def test_tell_errors():
    opt = make("pso", "pso1")
    (r,) = opt.ask(1)
    with pytest.raises(ValueError, match="finite"):
        opt.tell(r.id, float("nan"))
    with pytest.raises(KeyError):
        opt.tell(r.id + 100, 1.0)
    opt.tell(r.id, 1.0)
    with pytest.raises(KeyError):
        opt.tell(r.id, 1.0)  # told twice
    with pytest.raises(ValueError):
        opt.ask(0)


def _executor_run(executor, cliff8):
    return run(make("pgrl", "pgrl2", seed=2), cliff8, 300, executor=executor, noise_seed=9)


def test_executors_match_serial(cliff8):
    serial = _executor_run(None, cliff8)
    with ThreadPoolExecutor(2) as ex:
        threads = _executor_run(ex, cliff8)
    with ProcessPoolExecutor(2) as ex:
        procs = _executor_run(ex, cliff8)
    for other in (threads, procs):
        assert [t.value for t in other.trials] == [t.value for t in serial.trials]
        np.testing.assert_array_equal(other.recommendation.x, serial.recommendation.x)


def test_progress_callback_and_early_stop(cliff8):
    seen = []

    def progress(p):
        seen.append(p.trials_done)
        return p.trials_done >= 100

    result = run(make("pso", "pso1"), cliff8, 1000, progress=progress)
    assert result.stopped_early
    assert result.n_trials == seen[-1] == 120  # batches of 30: stops after the 4th
    assert seen == [30, 60, 90, 120]


def test_noise_seed_changes_values(cliff8):
    a = run(make("random", None), cliff8, 30, noise_seed=0)
    b = run(make("random", None), cliff8, 30, noise_seed=1)
    assert [t.x.tolist() for t in a.trials] == [t.x.tolist() for t in b.trials]
    assert [t.value for t in a.trials] != [t.value for t in b.trials]


def test_archive_prefers_enough_samples():
    arch = Archive()
    arch.add(np.array([0.1]), 5.0)  # lucky single sample
    for v in (1.0, 2.0, 3.0):
        arch.add(np.array([0.2]), v)
    x, mean, n = arch.best(3)
    assert x.tolist() == [0.2] and mean == 2.0 and n == 3
    assert arch.stats(np.array([0.3])) == (pytest.approx(float("nan"), nan_ok=True), 0)


def test_recommend_before_any_trial_is_the_start():
    x0 = np.linspace(0.1, 0.8, 8)
    opt = registry.create("pgrl", n_dims=8, budget=100, seed=0, x0=x0)
    rec = opt.recommend()
    np.testing.assert_array_equal(rec.x, x0)
    assert math.isnan(rec.mean_value) and rec.n_samples == 0
    # PGRL starts from x0: the first requests are the policy itself
    assert all(np.array_equal(r.x, x0) for r in opt.ask(3))


def test_run_resumed_with_trial_offset_equals_one_run(cliff8):
    whole = run(make("pgrl", "pgrl2", seed=6), cliff8, 400, noise_seed=3)
    opt = make("pgrl", "pgrl2", seed=6)
    first = run(opt, cliff8, 150, noise_seed=3)
    resumed = make("pgrl", "pgrl2", seed=0)
    resumed.load_state_dict(json.loads(json.dumps(opt.state_dict())))
    second = run(resumed, cliff8, 250, noise_seed=3, trial_offset=150)
    assert [t.value for t in first.trials + second.trials] == [t.value for t in whole.trials]
    assert [t.index for t in second.trials] == list(range(150, 400))
    np.testing.assert_array_equal(second.recommendation.x, whole.recommendation.x)
