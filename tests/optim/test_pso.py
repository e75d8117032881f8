"""PSO's rules: the velocity update by hand, the walls, the restart trigger."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitopt.optim.pso import (
    PRESETS,
    PSO,
    PSOSettings,
    clip_to_box,
    pso_velocity,
    seeded_swarm,
    swarm_spread,
)


def test_velocity_by_hand():
    v = pso_velocity(
        np.array([[0.1, -0.2]]),
        np.array([[0.5, 0.5]]),
        np.array([[0.6, 0.4]]),
        np.array([0.9, 0.1]),
        np.array([[0.5, 0.25]]),
        np.array([[1.0, 0.5]]),
        w=0.3,
        c1=1.0,
        c2=0.5,
    )
    # 0.3*0.1 + 1*0.5*0.1 + 0.5*1*0.4 ; 0.3*-0.2 + 1*0.25*-0.1 + 0.5*0.5*-0.4
    np.testing.assert_allclose(v, [[0.28, -0.185]])


def test_clip_zeroes_velocity_at_wall():
    x, v = clip_to_box(np.array([[1.2, 0.5, -0.1]]), np.array([[0.3, 0.2, -0.4]]))
    np.testing.assert_array_equal(x, [[1.0, 0.5, 0.0]])
    np.testing.assert_array_equal(v, [[0.0, 0.2, 0.0]])


def test_spread_is_sum_of_euclidean_distances():
    assert swarm_spread(
        np.array([[0.0, 0.0], [0.3, 0.4], [0.6, 0.8]]), np.zeros(2)
    ) == pytest.approx(1.5)


def _one_iteration(opt, fitness):
    for r in opt.ask(10_000):
        opt.tell(r.id, fitness(r.x))


def test_update_uses_generator_and_bests():
    st = PSOSettings(J=4, w=0.3, c1=1.0, c2=1.0, tau=0.0)
    opt = PSO(3, seed=7, settings=st)
    fitness = lambda x: -float(np.sum((x - 0.3) ** 2))  # noqa: E731
    _one_iteration(opt, fitness)
    x_before = opt.x.copy()
    means = np.array([fitness(x) for x in x_before])
    rng = np.random.default_rng()
    rng.bit_generator.state = opt.rng.bit_generator.state
    chi1 = rng.uniform(0, 1, size=x_before.shape)
    chi2 = rng.uniform(0, 1, size=x_before.shape)
    opt.ask(1)  # digests the iteration and moves the swarm
    g = x_before[np.argmax(means)]
    v = 1.0 * chi1 * 0.0 + 1.0 * chi2 * (g - x_before)  # v0 = 0, p = x at the start
    x_expected, v_expected = clip_to_box(x_before + v, v)
    np.testing.assert_allclose(opt.x, x_expected)
    np.testing.assert_allclose(opt.v, v_expected)
    np.testing.assert_allclose(opt.p, x_before)
    np.testing.assert_allclose(opt.p_val, means)
    assert list(opt.p_n) == [3, 3, 3, 3]


def test_personal_best_only_on_strictly_better_mean():
    opt = PSO(2, seed=0, settings=PSOSettings(J=2, tau=0.0))
    _one_iteration(opt, lambda x: 1.0)
    p0 = opt.x.copy()
    _one_iteration(opt, lambda x: 1.0)  # equal: not better
    opt.ask(1)
    np.testing.assert_allclose(opt.p, p0)


def test_restart_trigger():
    # tau huge: the swarm counts as converged after the first iteration
    opt = PSO(2, seed=3, settings=PSOSettings(J=5, tau=1e9))
    _one_iteration(opt, lambda x: float(x[0]))
    x_old = opt.x.copy()
    opt.ask(1)
    assert opt.restarts == 1
    assert not np.allclose(opt.x, x_old)
    np.testing.assert_array_equal(opt.v, 0.0)
    assert np.all(np.isneginf(opt.p_val))
    # the record survives the restart
    best_old = x_old[np.argmax(x_old[:, 0])]
    np.testing.assert_array_equal(opt.recommend().x, best_old)


def test_no_restart_above_threshold():
    opt = PSO(2, seed=3, settings=PSOSettings(J=5, tau=0.0))
    for _ in range(5):
        _one_iteration(opt, lambda x: float(x[0]))
    opt.ask(1)
    assert opt.restarts == 0


def test_restart_when_spread_below_tau():
    st = PSOSettings(J=3, tau=0.3)
    opt = PSO(2, seed=1, settings=st)
    opt.ask(100)  # initialise
    opt._pending.clear()
    opt.x = np.array([[0.5, 0.5], [0.55, 0.5], [0.5, 0.58]])  # spread 0.05 + 0.08 from p_g
    opt._sum, opt._n = np.array([3.0, 0.0, 0.0]), np.array([3, 3, 3])
    opt._queue.clear()
    opt.ask(1)
    assert opt.restarts == 1


def test_presets_match_paper():
    assert (PRESETS["pso1"].J, PRESETS["pso1"].c1, PRESETS["pso1"].c2) == (10, 1.0, 1.0)
    assert (PRESETS["pso2"].J, PRESETS["pso2"].c1, PRESETS["pso2"].c2) == (20, 0.5, 0.5)
    assert all(p.tau == 0.3 and p.w == 0.3 for p in PRESETS.values())


def test_batch_is_J_times_three():
    opt = PSO(4, seed=0, settings=PRESETS["pso1"])
    assert len(opt.ask(1000)) == 30


def test_it_says_its_generation_and_restarts():
    opt = PSO(3, seed=0, settings=PSOSettings(J=4, tau=0.9))
    rng = np.random.default_rng(0)
    assert opt.stage() == (
        "PSO generation 1: 4 particles, 3 trials each (no restart yet: a new random swarm "
        "once the particles' distances to the best add up to less than 0.9)"
    )
    while opt.restarts == 0:
        for request in opt.ask(100):
            opt.tell(request.id, float(-np.sum((request.x - 0.5) ** 2) + 0.01 * rng.normal()))
    assert opt.stage().startswith(f"PSO generation {opt.iteration + 1}: 4 particles")
    assert "(1 restart: " in opt.stage()


def test_a_swarm_seeded_around_the_start_has_its_first_particle_there():
    x0 = np.array([0.2, 0.5, 0.98])
    st = PSOSettings(J=6, start_spread=0.05)
    opt = PSO(3, seed=4, settings=st, x0=x0)
    first = np.array([r.x for r in opt.ask(1000)][:: st.samples_per_vector])
    expected = seeded_swarm(x0, 6, 0.05, np.random.default_rng(4))
    np.testing.assert_allclose(first, expected)
    np.testing.assert_array_equal(first[0], x0)
    assert np.all((first >= 0.0) & (first <= 1.0))  # clipped to the box (x0[2] near a wall)
    assert np.max(np.abs(first - x0)) < 0.3  # around the start, not across the box
    # a restart still draws a uniform swarm, as in the paper
    restarting = PSO(3, seed=4, settings=PSOSettings(J=6, start_spread=0.05, tau=1e9), x0=x0)
    _one_iteration(restarting, lambda x: float(x[0]))
    restarting.ask(1)
    assert restarting.restarts == 1 and np.max(np.abs(restarting.x - x0)) > 0.3


def test_without_a_spread_the_start_is_ignored_and_the_swarm_uniform():
    plain = PSO(3, seed=4, settings=PSOSettings(J=6))
    given = PSO(3, seed=4, settings=PSOSettings(J=6), x0=np.full(3, 0.5))
    plain.ask(1)
    given.ask(1)
    np.testing.assert_array_equal(plain.x, given.x)
    with pytest.raises(ValueError, match="x0"):
        PSO(3, seed=4, settings=PSOSettings(start_spread=0.1))
    with pytest.raises(ValueError):
        PSOSettings(start_spread=-0.1)


def test_a_spread_at_its_default_is_not_part_of_a_runs_identity():
    from gaitopt.optim.base import identity_settings

    assert "start_spread" not in identity_settings(PRESETS["pso1"])
    seeded = identity_settings(PSOSettings(start_spread=0.05))
    assert seeded["start_spread"] == 0.05


def _noisy(seed):
    rng = np.random.default_rng(seed)
    return lambda x: -float(np.sum((x - 0.3) ** 2)) + float(rng.normal(0.0, 0.05))


def test_its_own_output_is_the_global_best_the_next_ask_forms_without_changing_the_state():
    opt = PSO(3, seed=4, settings=PSOSettings(J=5, tau=0.0))
    fitness = _noisy(0)
    for _ in range(3):
        _one_iteration(opt, fitness)
    before = json.dumps(opt.state_dict())
    own = opt.own_recommendation()
    assert json.dumps(opt.state_dict()) == before  # read, not digested
    opt.ask(1)  # digests the generation
    g = opt.g_index
    np.testing.assert_array_equal(own.x, opt.p[g])
    assert (own.mean_value, own.n_samples) == (opt.p_val[g], opt.p_n[g])


def test_its_own_output_keeps_the_best_global_best_across_restarts():
    # tau huge: every generation restarts the swarm, forgetting its bests
    opt = PSO(2, seed=2, settings=PSOSettings(J=4, tau=1e9))
    fitness = _noisy(1)
    best = -np.inf
    for _ in range(4):
        requests = opt.ask(10_000)
        values = [fitness(r.x) for r in requests]
        for r, v in zip(requests, values, strict=True):
            opt.tell(r.id, v)
        best = max(best, max(np.mean(values[i : i + 3]) for i in range(0, len(values), 3)))
    [first] = opt.ask(1)  # the fourth generation digested, the swarm restarted
    assert opt.restarts == 4 and np.all(np.isinf(opt.p_val))
    own = opt.own_recommendation()
    assert own.mean_value == pytest.approx(best) and own.n_samples == 3
    # a partly told generation does not count; the record survives a state round trip
    opt.tell(first.id, 10.0)
    assert opt.own_recommendation().mean_value == pytest.approx(best)
    again = PSO(2, seed=0, settings=opt.settings)
    again.load_state_dict(json.loads(json.dumps(opt.state_dict())))
    assert again.own_recommendation().mean_value == pytest.approx(best)


def test_a_state_stored_before_the_record_gives_the_current_swarms_global_best():
    opt = PSO(2, seed=3, settings=PSOSettings(J=3, tau=0.0))
    fitness = _noisy(2)
    for _ in range(2):
        _one_iteration(opt, fitness)
    opt.ask(1)
    state = opt.state_dict()
    del state["algo"]["record"]
    again = PSO(2, seed=0, settings=opt.settings)
    again.load_state_dict(state)
    assert again.own_recommendation().mean_value == opt.p_val[opt.g_index]
