"""PGRL's rules pinned with hand-computed numbers and scripted fitness values."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

from gaitopt.optim.pgrl import (
    PGRL,
    PRESETS,
    PGRLSettings,
    needs_another_sample,
    pgrl_adjustment,
    pgrl_step,
    step_length,
    step_size,
)


def test_adjustment_by_hand():
    offsets = np.array(
        [
            [-1, 0, 1, 1, 1],
            [0, 1, 1, -1, 1],
            [1, -1, 0, 0, -1],
            [1, 0, -1, 0, -1],
        ]
    )
    values = np.array([1.0, 2.0, 3.0, 4.0])
    # dim 0: -{1} 0{2} +{3,4}: 0 group loses -> 3.5 - 1
    # dim 1: -{3} 0{1,4}=2.5 +{2}: 2.5 > 2 but not > 3 -> 2 - 3
    # dim 2: -{4} 0{3} +{1,2}=1.5 -> 1.5 - 4
    # dim 3: +{1} -{2} 0{3,4}=3.5 beats both -> 0
    # dim 4: 0 group empty -> 0
    a = pgrl_adjustment(offsets, values)
    np.testing.assert_allclose(a, [2.5, -1.0, -2.5, 0.0, 0.0])


def test_adjustment_tie_with_zero_group_moves():
    # z0 == z+ is not "z0 > z+": the otherwise branch applies
    a = pgrl_adjustment(np.array([[0], [1], [-1]]), np.array([2.0, 2.0, 1.0]))
    np.testing.assert_allclose(a, [1.0])


@pytest.mark.parametrize("missing", [-1, 0, 1])
def test_adjustment_empty_group_leaves_dimension(missing):
    signs = [s for s in (-1, 0, 1) if s != missing]
    offsets = np.array([[signs[0], -1], [signs[1], 0], [signs[0], 1]])
    a = pgrl_adjustment(offsets, np.array([5.0, 1.0, 3.0]))
    assert a[0] == 0.0  # one group of dimension 0 is empty
    assert a[1] == pytest.approx(3.0 - 5.0)  # dimension 1 has all three groups


def test_adjustment_zero_group_best_gives_zero():
    offsets = np.array([[-1], [0], [1]])
    assert pgrl_adjustment(offsets, np.array([1.0, 5.0, 3.0]))[0] == 0.0


def test_step_normalises_and_clips():
    x = np.array([0.5, 0.5, 0.995])
    a = np.array([3.0, -4.0, 0.0])
    np.testing.assert_allclose(pgrl_step(x, a, 0.1), [0.56, 0.42, 0.995])
    np.testing.assert_allclose(
        pgrl_step(np.array([0.99, 0.5]), np.array([1.0, 0.0]), 0.5), [1.0, 0.5]
    )


def test_zero_adjustment_no_step():
    x = np.array([0.2, 0.7])
    np.testing.assert_array_equal(pgrl_step(x, np.zeros(2), 0.5), x)


def test_step_size_schedule():
    kw = dict(eta_max=0.7, eta_min=0.1, g=100, S=1000)
    assert step_size(0, **kw) == 0.7
    assert step_size(99, **kw) == 0.7
    assert step_size(100, **kw) == pytest.approx(0.7)
    assert step_size(550, **kw) == pytest.approx(0.4)
    assert step_size(1000, **kw) == pytest.approx(0.1)
    assert step_size(1300, **kw) == pytest.approx(0.1)
    assert step_size(500, eta_max=0.7, eta_min=0.1, g=1000, S=1000) == 0.7


def test_step_length_units():
    assert step_length(0.7, unit="eps", eps=0.015, n_dims=8) == pytest.approx(0.0105)
    assert step_length(0.7, unit="box", eps=0.015, n_dims=8) == 0.7
    assert step_length(0.5, unit="diagonal", eps=0.015, n_dims=4) == pytest.approx(1.0)
    assert step_length(0.5, unit="eps-diagonal", eps=0.01, n_dims=4) == pytest.approx(0.01)


def test_algorithm1_rule():
    assert needs_another_sample(1.01, 1, 1.0, nu=0.015, M=3)
    assert not needs_another_sample(1.02, 1, 1.0, nu=0.015, M=3)
    assert not needs_another_sample(1.0, 3, 1.0, nu=0.015, M=3)  # M reached
    assert not needs_another_sample(1.0, 1, 1.0, nu=0.015, M=1)


def _which_test(opt, x):
    for i in range(opt.settings.B):
        if np.array_equal(opt.test_policy(i), x):
            return i
    raise AssertionError("not a test policy")


def test_sequential_sampling_counts_and_batches():
    class FixedOffsets(PGRL):
        def _draw_offsets(self):
            return np.array([[1, 0], [-1, 1], [0, -1]])

    st = PGRLSettings(B=3, nu=0.1, M=3, policy_samples=2, eps=0.05, eta_max=1.0, eta_min=1.0)
    assert st.eta_unit == "eps-diagonal"
    opt = FixedOffsets(2, budget=100, seed=4, settings=st)
    # batch 1: the policy, twice
    reqs = opt.ask(100)
    assert len(reqs) == 2 and all(np.array_equal(r.x, [0.5, 0.5]) for r in reqs)
    for r in reqs:
        opt.tell(r.id, 1.0)  # z_pi = 1.0
    # scripted values per test policy, one per sample
    script = {0: [1.5], 1: [1.05, 1.05, 1.05], 2: [1.05, 1.4]}
    sizes = []
    while True:
        reqs = opt.ask(100)
        if np.array_equal(reqs[0].x, opt.x_pi) and opt.phase == "policy":
            break
        sizes.append(len(reqs))
        for r in reqs:
            i = _which_test(opt, r.x)
            opt.tell(r.id, script[i].pop(0))
    assert sizes == [3, 2, 1]  # first samples; then tests 1 and 2; then test 1 alone
    assert all(not v for v in script.values())
    hist = opt.history[-1]
    assert hist["test_samples"] == [1, 3, 2]
    # means: 1.5, 1.05, 1.225 -> dim0: -{1.05} 0{1.225} +{1.5} -> 0.45
    #                            dim1: -{1.225} 0{1.5} +{1.05} -> 0 group best -> 0
    step = 1.0 * 0.05 * np.sqrt(2)  # eta * eps * sqrt(N)
    expected = np.clip(np.array([0.5, 0.5]) + step * np.array([1.0, 0.0]), 0, 1)
    np.testing.assert_allclose(opt.x_pi, expected)
    assert hist["eta"] == 1.0 and hist["norm_a"] == pytest.approx(0.45)


def test_plain_pgrl_batch_and_step():
    st = PRESETS["pgrl"]
    opt = PGRL(3, budget=1000, seed=0, x0=np.array([0.2, 0.5, 0.8]), settings=st)
    reqs = opt.ask(1000)
    assert len(reqs) == st.B * 3  # no policy samples, three per test policy
    offsets = opt.offsets.copy()
    values = []
    for pos, r in enumerate(reqs):
        i = pos // 3  # queued in order: test 0 three times, test 1 three times, ...
        np.testing.assert_array_equal(r.x, opt.test_policy(i))
        v = float(np.sum(r.x * [1.0, -2.0, 0.5]))  # deterministic linear fitness
        values.append((i, v))
        opt.tell(r.id, v)
    means = np.array([np.mean([v for i, v in values if i == k]) for k in range(st.B)])
    a = pgrl_adjustment(offsets, means)
    opt.ask(1)  # triggers the update
    length = 0.7 * st.eps * np.sqrt(3)  # fixed eta 0.7, unit eps * sqrt(N) (eps-diagonal)
    np.testing.assert_allclose(opt.history[0]["step"], length if np.any(a) else 0.0)
    np.testing.assert_allclose(
        opt.x_pi, np.clip(np.array([0.2, 0.5, 0.8]) + length * a / np.linalg.norm(a), 0, 1)
    )


def test_policy_samples_count_in_schedule():
    # with SS the z_pi trials are counted: after one iteration s includes them
    opt = PGRL(2, budget=1000, seed=1, settings=PRESETS["pgrl2"].__class__(g=0, eta_min=0.1))
    n = 0
    while not opt.history:
        for r in opt.ask(1000):
            opt.tell(r.id, 1.0)
            n += 1
    # all values equal: Algorithm 1 takes M samples each -> 3 + 10 * 3 = 33 trials
    assert opt.history[0]["trials"] == 33
    assert opt.history[0]["eta"] == pytest.approx(0.7 - 33 / 1000 * 0.6)


def test_test_policies_clipped_at_wall():
    opt = PGRL(4, budget=100, seed=2, x0=np.zeros(4), settings=PRESETS["pgrl"])
    reqs = opt.ask(100)
    assert all(np.all(r.x >= 0.0) and np.all(r.x <= 1.0) for r in reqs)
    assert any(np.any(opt.offsets[i] == -1) for i in range(opt.settings.B))


def test_settings_validation():
    with pytest.raises(ValueError, match="eta_min"):
        PGRLSettings(eta_min=0.8, eta_max=0.7)
    with pytest.raises(ValueError, match="eps"):
        PGRLSettings(eps=math.nan)
    with pytest.raises(ValueError, match="policy_samples"):
        PGRLSettings(sequential_sampling=True, policy_samples=0)
    with pytest.raises(ValueError, match="eta_unit"):
        PGRLSettings(eta_unit="furlong")


def test_presets_match_paper():
    p1, p2 = PRESETS["pgrl1"], PRESETS["pgrl2"]
    assert (p1.nu, p1.B, p1.eps, p1.eta_max, p1.eta_min, p1.g) == (0.015, 10, 0.015, 0.7, 0.1, 100)
    assert (p2.eta_min, p2.sequential_sampling) == (0.3, True)
    plain = PRESETS["pgrl"]
    assert not plain.sequential_sampling and plain.samples_per_vector == 3
    assert plain.eta_min == plain.eta_max
    assert PRESETS["pgrl-ss"].sequential_sampling and PRESETS["pgrl-ss"].eta_min == 0.7
    assert PRESETS["pgrl-ss-as"] == p2


def test_it_says_which_iteration_and_what_its_trials_are_for(cliff8):
    from gaitopt.optim.pgrl import PGRL, PRESETS

    opt = PGRL(8, budget=200, seed=0, x0=cliff8.x_init, settings=PRESETS["pgrl2"])
    rng = np.random.default_rng(1)
    assert opt.stage() == "PGRL iteration 1: about to begin at the start gait"

    def batch() -> None:
        for request in opt.ask(200 - opt.n_told):
            opt.tell(request.id, cliff8(request.x, rng))

    batch()  # the policy's three trials (z_pi)
    assert opt.stage() == "PGRL iteration 1: the current policy, 3 trials (z_pi)"
    while opt.iteration == 0:
        batch()
        if opt.iteration == 0:
            assert opt.stage() == (
                "PGRL iteration 1: 10 test policies around the current one (each parameter "
                "moved by -0.015, 0 or +0.015 of its range)"
            )
    last = opt.history[-1]
    assert opt.stage().startswith("PGRL iteration 2: ")
    assert opt.stage().endswith(
        f"the last step moved the policy {last['step']:.4f} (eta {last['eta']:.2f})"
    )


@pytest.mark.parametrize("preset", ["pgrl", "pgrl2"])
def test_its_own_output_is_the_policy_after_the_step_its_trials_decide(preset):
    opt = PGRL(4, budget=500, seed=3, x0=np.full(4, 0.4), settings=PRESETS[preset])
    rng = np.random.default_rng(0)
    fitness = lambda x: -float(np.sum((x - 0.6) ** 2)) + float(rng.normal(0, 0.01))  # noqa: E731
    assert np.array_equal(opt.own_recommendation().x, np.full(4, 0.4))
    steps = 0
    while steps < 3:
        requests = opt.ask(1000)
        for r in requests[:-1]:
            opt.tell(r.id, fitness(r.x))
        # a batch told but for one trial: the policy, unmoved
        assert np.array_equal(opt.own_recommendation().x, opt.x_pi)
        opt.tell(requests[-1].id, fitness(requests[-1].x))
        before = json.dumps(opt.state_dict())
        own = opt.own_recommendation()
        assert json.dumps(opt.state_dict()) == before  # read, not stepped
        ahead = copy.deepcopy(opt)
        ahead.ask(1)  # what the next ask does: steps where the iteration's tests are done
        np.testing.assert_array_equal(own.x, ahead.x_pi)
        steps += ahead.iteration > opt.iteration
    assert not np.array_equal(own.x, np.full(4, 0.4))
    mean, n = opt.archive.stats(own.x)
    assert own.n_samples == n and (n == 0 or own.mean_value == mean)
