"""race-cma: the fall model, the CMA-ES core, the race and its recommendation."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from gaitopt.optim import fall_model, race_cma, registry
from gaitopt.optim.base import run
from gaitopt.optim.problems import make_problem
from gaitopt.optim.race_cma import RaceCMA, RaceCMASettings, reflect

FALL = 1.0  # the paper's fitness: below 1, d_exp was not reached


def pooled(sd_walk=0.05, sd_fall=0.2, mean_fall=0.3):
    return fall_model.Pooled(sd_walk, sd_fall, mean_fall)


# --- the fall model ------------------------------------------------------------------


def test_before_any_fall_the_estimate_is_the_plain_mean():
    values = [1.5, 1.6, 1.7]
    p = fall_model.pool([values], FALL, values)
    assert math.isnan(p.mean_fall)
    e = fall_model.estimate(values, FALL, p)
    assert e.value == pytest.approx(1.6) and e.n_samples == 3
    assert e.std_error == pytest.approx(0.1 / math.sqrt(3))


def test_one_fall_weighs_as_a_fall_with_jeffreys_probability():
    e = fall_model.estimate([1.6, 1.6, 1.6, 0.1], FALL, pooled())
    p = 1.5 / 5.0
    assert e.p_fall == pytest.approx(p)
    assert e.value == pytest.approx((1 - p) * 1.6 + p * 0.1)
    assert e.value < np.mean([1.6, 1.6, 1.6, 0.1])  # the fall share is not 1/4 but 3/10


def test_walks_without_falls_still_carry_the_risk_seen_elsewhere():
    few = fall_model.estimate([1.6] * 2, FALL, pooled())
    many = fall_model.estimate([1.6] * 40, FALL, pooled())
    assert few.value < many.value < 1.6  # three walks do not prove a gait never falls
    assert many.std_error < few.std_error
    assert few.value == pytest.approx((1 - 0.5 / 3) * 1.6 + 0.5 / 3 * 0.3)


def test_a_fitness_entirely_below_the_threshold_is_the_plain_mean():
    values = [-0.3, -0.1, -0.2]
    e = fall_model.estimate(values, FALL, fall_model.pool([values], FALL, values))
    assert e.value == pytest.approx(-0.2)


def test_pooled_spreads_are_within_vector():
    per_vector = [[1.0, 1.2], [1.5, 1.7], [0.1, 0.5]]  # walks differ by 0.2, falls by 0.4
    p = fall_model.pool(per_vector, FALL, [v for vs in per_vector for v in vs])
    assert p.sd_walk == pytest.approx(math.sqrt((0.02 + 0.02) / 2))
    assert p.sd_fall == pytest.approx(math.sqrt(0.08))
    assert p.mean_fall == pytest.approx(0.3)


def test_logistic_fall_model_finds_the_edge():
    rng = np.random.default_rng(0)
    z = rng.standard_normal((60, 4))
    fell = (z[:, 0] + 0.3 * rng.standard_normal(60) > 0.5).astype(float)
    coef = fall_model.fit_fall_logit(z, fell)
    assert coef[1] > 3 * np.max(np.abs(coef[2:]))
    at = np.zeros((2, 4))
    at[:, 0] = [-2.0, 2.0]
    low, high = fall_model.fall_probability(coef, at)
    assert low < 0.1 and high > 0.9


# --- the optimiser ---------------------------------------------------------------------


def test_reflect_folds_into_the_box():
    x = np.array([0.3, 1.2, -0.3, 2.5, -1.6])
    np.testing.assert_allclose(reflect(x), [0.3, 0.8, 0.3, 0.5, 0.4])


def test_samples_do_not_depend_on_the_basis_lapack_picks_for_equal_eigenvalues():
    """C with a 3-fold eigenvalue: another orthonormal basis of that eigenspace (as
    another CPU's LAPACK may return) must give the same candidates, up to rounding."""
    from gaitopt.optim.race_cma import Distribution

    dist = Distribution.start(np.full(4, 0.5), 0.1)
    dist.C = np.diag([2.0, 1.0, 1.0, 1.0])
    B, D = dist.factor()
    angle = 0.7  # a rotation of two eigenvectors of eigenvalue 1 (eigh sorts D ascending)
    pair = np.flatnonzero(np.isclose(D, 1.0))[:2]
    rotation = np.eye(4)
    rotation[np.ix_(pair, pair)] = [
        [math.cos(angle), -math.sin(angle)],
        [math.sin(angle), math.cos(angle)],
    ]
    other = Distribution.start(np.full(4, 0.5), 0.1)
    other.C = dist.C.copy()
    other.factor = lambda: (B @ rotation, D)  # what the other LAPACK returns
    np.testing.assert_allclose(B @ rotation @ np.diag(D**2) @ (B @ rotation).T, dist.C, atol=1e-15)
    a = dist.sample(np.random.default_rng(3), 6)
    b = other.sample(np.random.default_rng(3), 6)
    assert np.max(np.abs(a - b)) < 1e-12


def test_cma_core_converges_on_the_noise_free_sphere():
    sphere = make_problem("sphere", 8)
    opt = registry.create("race-cma", n_dims=8, budget=800, seed=0, x0=sphere.x_init)
    rec = run(opt, sphere, 800).recommendation
    assert sphere.value(sphere.x_init) < -0.3 and sphere.value(rec.x) > -1e-3


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_on_the_cliff_it_improves_on_the_start_and_knows_how_sure(seed, cliff8):
    opt = registry.create("race-cma", n_dims=8, budget=300, seed=seed, x0=cliff8.x_init)
    result = run(opt, cliff8, 300, noise_seed=seed)
    rec = result.recommendation
    assert cliff8.value(rec.x) > cliff8.value(cliff8.x_init) + 0.1
    # the race gives the winner many trials; its estimate is within 3 standard errors
    assert rec.n_samples >= 10 and 0 < rec.std_error < 0.1
    assert abs(rec.mean_value - cliff8.value(rec.x)) < 3 * rec.std_error + 0.02


def test_when_everything_else_falls_the_start_is_recommended():
    """The start is always in the race: a team never gets a gait worse than its own."""
    x0 = np.full(4, 0.5)

    def objective(x: np.ndarray, rng: np.random.Generator) -> float:
        if np.array_equal(x, x0):
            return 1.3 + 0.05 * float(rng.standard_normal())
        return 0.2 * float(rng.random())  # every other gait falls

    opt = RaceCMA(4, budget=200, seed=0, x0=x0)
    rec = run(opt, objective, 200).recommendation
    assert np.array_equal(rec.x, x0) and rec.n_samples >= 10
    assert 1.0 < rec.mean_value < 1.4


def test_race_spends_its_share_on_the_entrants(cliff8):
    opt = RaceCMA(8, budget=500, seed=3, x0=cliff8.x_init)
    run(opt, cliff8, 500)
    assert opt.phase == "race" and len(opt.race) <= 2  # the last round decides between two
    race_trials = 500 - opt.race_start_told
    assert 100 <= race_trials < 100 + opt.lam + 1


@pytest.mark.parametrize("budget", [60, 200, 333])
def test_it_says_when_the_race_will_begin_and_then_how_it_goes(cliff8, budget):
    opt = RaceCMA(8, budget=budget, seed=5, x0=cliff8.x_init)
    rng = np.random.default_rng(0)
    predicted, stages = [], []
    while opt.n_told < budget:
        predicted.append((opt.phase, opt.race_begins()))
        stages.append(opt.stage())
        batch = opt.ask(budget - opt.n_told)
        for request in batch:
            opt.tell(request.id, cliff8(request.x, rng))
    assert opt.restarts == 0 and opt.phase == "race"
    begins = opt.race_start_told
    assert budget - begins >= round(0.2 * budget)  # the race holds its share, or more
    assert all(p == begins for _, p in predicted)  # said from the first trial on
    searching = [s for (phase, _), s in zip(predicted, stages, strict=True) if phase == "search"]
    assert searching and all(f"from trial {begins + 1} on, a race" in s for s in searching)
    racing = [s for (phase, _), s in zip(predicted, stages, strict=True) if phase == "race"]
    assert racing[0].startswith("racing to choose the recommendation: round 1 of ")
    assert (
        RaceCMA(8, budget=100, seed=0, settings=RaceCMASettings(race_fraction=0.0)).race_begins()
        is None
    )


def test_bad_settings_are_refused():
    for bad in (
        {"sigma0": 0.0},
        {"race_size": 1},
        {"race_fraction": 1.0},
        {"fall_below": float("nan")},
        {"popsize": 1},
        {"first_step": 0.0},
        {"first_step": float("inf")},
        {"mean_rate": 0.0},
        {"mean_rate": 1.5},
        {"fall_model_radial": "yes"},
    ):
        with pytest.raises(ValueError):
            RaceCMASettings(**bad)
    with pytest.raises(ValueError, match="unknown setting"):
        registry.create("race-cma", n_dims=2, budget=10, seed=0, step=1)


def test_state_of_other_settings_is_refused(cliff8, drive):
    opt = RaceCMA(8, budget=100, seed=0, x0=cliff8.x_init)
    drive(opt, cliff8, 20)
    state = json.loads(json.dumps(opt.state_dict()))
    other = RaceCMA(8, budget=100, seed=0, settings=RaceCMASettings(sigma0=0.2))
    with pytest.raises(ValueError, match="settings"):
        other.load_state_dict(state)


def test_the_first_trial_is_the_start_and_a_generation_is_one_batch(cliff8):
    opt = RaceCMA(8, budget=200, seed=0, x0=cliff8.x_init)
    batch = opt.ask(1000)
    assert np.array_equal(batch[0].x, cliff8.x_init)
    assert len(batch) == opt.lam + 1 == 4 + int(3 * math.log(8)) + 1


def test_top_by_mean_makes_the_protocols_choice():
    """The benchmark's stand-in for the paper's protocol picks what the protocol picks."""
    from types import SimpleNamespace

    from gaitopt.experiments.protocol import candidates
    from gaitopt.optim.evaluate import top_by_mean

    rng = np.random.default_rng(0)
    pool = [tuple(rng.random(3).round(3)) for _ in range(12)]
    trials = [(np.array(pool[int(rng.integers(12))]), float(rng.integers(0, 4))) for _ in range(40)]
    records = [
        SimpleNamespace(x=list(x), fitness=v, trial_index=i) for i, (x, v) in enumerate(trials)
    ]
    expected = [tuple(c.x) for c in candidates(records)[:5]]
    assert [tuple(x) for x in top_by_mean(trials, 5)] == expected


# --- the successor's settings (race-cma2) ------------------------------------------------


def test_the_successors_settings_leave_race_cmas_identity_and_states_as_they_were(cliff8, drive):
    from dataclasses import asdict

    from gaitopt.optim.base import identity_settings

    before = {
        "sigma0", "popsize", "race_fraction", "race_size", "fall_below", "sigma_max",
        "restart_sigma", "fall_window_generations",
    }  # fmt: skip
    assert set(identity_settings(RaceCMASettings())) == before
    successor = race_cma.PRESETS["race-cma2"]
    assert set(identity_settings(successor)) == before | {
        "first_step", "mean_rate", "fall_model_radial",
    }  # fmt: skip
    assert set(identity_settings(race_cma.PRESETS["race-cma3"])) == before | {
        "first_step", "mean_rate", "fall_model_radial", "mirrored",
    }  # fmt: skip
    two_point = replace(race_cma.PRESETS["race-cma3"], step_size="tpa")
    assert set(identity_settings(two_point)) == before | {
        "first_step", "mean_rate", "fall_model_radial", "mirrored", "step_size",
    }  # fmt: skip
    assert set(identity_settings(race_cma.PRESETS["race-cma4"])) == before | {
        "first_step", "mean_rate", "fall_model_radial", "mirrored", "fall_lookahead",
    }  # fmt: skip
    assert set(identity_settings(race_cma.PRESETS["race-cma5"])) == before | {
        "first_step", "mean_rate", "fall_model_radial", "mirrored", "fall_lookahead",
        "wide_first_step",
    }  # fmt: skip
    assert set(identity_settings(race_cma.PRESETS["race-cma6"])) == before | {
        "first_step", "mean_rate", "fall_model_radial", "mirrored", "fall_lookahead",
        "wide_first_step", "walls",
    }  # fmt: skip
    assert set(identity_settings(race_cma.PRESETS["race-cma7"])) == before | {
        "first_step", "mean_rate", "fall_model_radial", "mirrored", "fall_lookahead",
        "wide_first_step", "walls", "race_full_budget",
    }  # fmt: skip
    # a state saved before the fields existed still loads into race-cma
    opt = RaceCMA(8, budget=100, seed=0, x0=cliff8.x_init)
    drive(opt, cliff8, 20)
    state = json.loads(json.dumps(opt.state_dict()))
    for key in (
        "first_step", "mean_rate", "fall_model_radial", "mirrored", "step_size",
        "fall_lookahead", "wide_first_step", "narrow_within_generations",
        "narrow_at_fall_excess", "walls", "race_full_budget",
    ):  # fmt: skip
        del state["algo"]["settings"][key]
    del state["algo"]["wide"]
    for key in ("last_step", "tpa_s"):  # the distribution's two-point fields, too
        del state["algo"]["dist"][key]
    again = RaceCMA(8, budget=100, seed=0, x0=cliff8.x_init)
    again.load_state_dict(state)
    assert asdict(again.settings) == asdict(RaceCMASettings())
    with pytest.raises(ValueError, match="settings"):
        RaceCMA(8, budget=100, seed=0, settings=successor).load_state_dict(state)


@pytest.mark.parametrize("n_dims", [4, 16])
def test_first_step_gives_the_same_reach_in_every_dimension(n_dims):
    st = RaceCMASettings(first_step=0.2)
    opt = RaceCMA(n_dims, budget=100, seed=0, settings=st)
    assert opt.dist.sigma == pytest.approx(0.2 / math.sqrt(n_dims))
    assert RaceCMA(n_dims, budget=100, seed=0).dist.sigma == 0.05  # sigma0 without it


def test_mean_rate_moves_the_mean_that_share_of_the_step():
    from gaitopt.optim.race_cma import Distribution, cma_params

    rng = np.random.default_rng(4)
    xs = rng.uniform(0.3, 0.7, (8, 5))
    values = rng.standard_normal(8)
    moved = []
    for rate in (1.0, 0.5):
        d = Distribution.start(np.full(5, 0.5), 0.1)
        d.update(xs, values, cma_params(5, 8), sigma_max=0.5, mean_rate=rate)
        moved.append(d.m - 0.5)
    np.testing.assert_allclose(moved[1], 0.5 * moved[0])
    assert np.linalg.norm(moved[0]) > 0.01


def test_the_radial_fall_model_sees_falls_all_around_the_mean():
    """Walks near the mean, falls at a distance in every direction: the linear model
    cannot tell a far candidate from a near one, the radial one can."""
    rng = np.random.default_rng(6)
    n = 6
    z = rng.standard_normal((60, n)) * 1.5
    fell = (np.linalg.norm(z, axis=1) > 1.5 * math.sqrt(n)).astype(float)
    near, far = np.zeros((1, n)), np.full((1, n), 2.5)
    found = {}
    for radial in (False, True):
        opt = RaceCMA(n, budget=100, seed=0, settings=RaceCMASettings(fall_model_radial=radial))
        coef = fall_model.fit_fall_logit(opt._fall_features(z), fell)
        p = [
            float(fall_model.fall_probability(coef, opt._fall_features(c))[0]) for c in (near, far)
        ]
        found[radial] = p
    assert 0.3 < found[False][0] and abs(found[False][1] - found[False][0]) < 0.5
    assert found[True][0] < 0.1 and found[True][1] > 0.9


def test_the_successor_improves_on_the_start_of_a_held_out_problem(cliff8):
    prob = make_problem("cliff-two-basins", 4)
    opt = registry.create(
        "race-cma", n_dims=4, budget=300, seed=1, x0=prob.x_init, preset="race-cma2"
    )
    rec = run(opt, prob, 300, noise_seed=1).recommendation
    assert prob.value(rec.x) > prob.value(prob.x_init) + 0.1


# --- mirrored sampling with pairwise selection (race-cma3) -------------------------------


@pytest.mark.parametrize("lam", [8, 9])
def test_mirrored_normals_come_in_opposite_pairs(lam):
    z = race_cma.mirrored_normals(np.random.default_rng(3), lam, 5)
    half = lam // 2
    assert z.shape == (lam, 5)
    np.testing.assert_array_equal(z[half : 2 * half], -z[:half])
    if lam % 2:
        assert not np.allclose(np.abs(z[-1]), np.abs(z[:half]), atol=1e-3)  # drawn alone


def test_pairwise_selection_keeps_only_the_better_of_each_pair():
    values = np.array([3.0, 1.0, 2.0, 5.0, 0.0, 2.0, 7.0])  # pairs (0, 3), (1, 4), (2, 5)
    out = race_cma.pairwise_selectable(values)
    assert out.tolist() == [-np.inf, 1.0, 2.0, 5.0, -np.inf, -np.inf, 7.0]
    # each pair has exactly one selectable member, the unpaired last one is kept
    assert np.isfinite(out).sum() == 4


def _log_sigma_drift(pairwise: bool, lam: int = 10, n: int = 8, generations: int = 400) -> float:
    """Mean change of ln sigma per generation when the values are pure noise."""
    from gaitopt.optim.race_cma import Distribution, cma_params

    rng = np.random.default_rng(21)
    d = Distribution.start(np.full(n, 0.5), 0.01)
    p = cma_params(n, lam)
    for _ in range(generations):
        xs = d.sample(rng, lam, mirrored=True)
        values = rng.standard_normal(lam)
        if pairwise:
            values = race_cma.pairwise_selectable(values)
        d.update(xs, values, p, sigma_max=0.5)
    return math.log(d.sigma / 0.01) / generations


def test_pairwise_selection_keeps_the_step_size_unbiased_under_pure_noise():
    """Without a signal the step size should neither grow nor shrink on average; two
    selected mirrors cancel in the mean, shorten the path and shrink it."""
    assert abs(_log_sigma_drift(pairwise=True)) < 0.01
    assert _log_sigma_drift(pairwise=False) < -0.02


def test_the_mirrored_preset_changes_only_the_sampling(cliff8, drive):
    plain = RaceCMA(8, budget=60, seed=2, x0=cliff8.x_init, settings=race_cma.PRESETS["race-cma2"])
    mirrored = RaceCMA(
        8, budget=60, seed=2, x0=cliff8.x_init, settings=race_cma.PRESETS["race-cma3"]
    )
    assert replace(race_cma.PRESETS["race-cma3"], mirrored=False) == race_cma.PRESETS["race-cma2"]
    first = [r.x for r in mirrored.ask(mirrored.lam + 1)][1:]  # the mean, then lambda
    m = mirrored.dist.m
    half = mirrored.lam // 2
    np.testing.assert_allclose(
        np.asarray(first[:half]) - m, -(np.asarray(first[half : 2 * half]) - m), atol=1e-12
    )
    assert plain.lam == mirrored.lam
    with pytest.raises(ValueError, match="mirrored must be true or false"):
        RaceCMASettings(mirrored=1)


# --- two-point step-size adaptation (step_size="tpa") ------------------------------------------


def test_the_rank_difference_of_a_worked_example():
    values = np.array([0.5, 3.0, 1.0, 2.0, 0.0])  # ahead = row 1 (best), behind = row 4
    assert race_cma.tpa_rank_difference(values, 1, 4) == 1.0  # best and worst
    assert race_cma.tpa_rank_difference(values, 4, 1) == -1.0
    # ahead = row 2 (3rd of 5: two above it), behind = row 0 (4th: three above it)
    assert race_cma.tpa_rank_difference(values, 2, 0) == pytest.approx((3 - 2) / 4)
    assert race_cma.tpa_rank_difference(np.ones(5), 0, 3) == 0.0  # a tie tells nothing


def test_the_two_point_pair_lies_along_the_direction_ahead_and_behind():
    z = race_cma.mirrored_normals(np.random.default_rng(4), 8, 5)
    direction = np.array([1.0, 2.0, 0.0, -1.0, 0.5])
    out = race_cma.tpa_pair(z, direction, 4)
    assert np.linalg.norm(out[0]) == pytest.approx(np.linalg.norm(z[0]))  # length kept
    unit = direction / np.linalg.norm(direction)
    np.testing.assert_allclose(out[0] / np.linalg.norm(out[0]), unit)
    np.testing.assert_array_equal(out[4], -out[0])
    rest = [1, 2, 3, 5, 6, 7]
    np.testing.assert_array_equal(out[rest], z[rest])


def _log_sigma_change(values_of, n: int = 8, lam: int = 10, generations: int = 300) -> float:
    """Mean change of ln sigma per generation under two-point adaptation, with the
    candidates' values ``values_of(xs, rng)``."""
    from gaitopt.optim.race_cma import Distribution, cma_params

    rng = np.random.default_rng(23)
    d = Distribution.start(np.full(n, 0.5), 0.01)
    p = cma_params(n, lam)
    for _ in range(generations):
        xs = d.sample(rng, lam, mirrored=True, two_point=True)
        values = values_of(xs, rng)
        d.update(xs, race_cma.pairwise_selectable(values), p, 0.5, two_point_values=values)
    return math.log(d.sigma / 0.01) / generations


def test_two_point_adaptation_does_not_drift_under_pure_noise_and_grows_on_a_slope():
    noise = _log_sigma_change(lambda xs, rng: rng.standard_normal(len(xs)), generations=400)
    assert abs(noise) < 0.01
    slope = np.linspace(1.0, -0.5, 8)  # a linear function: longer steps always pay
    growth = _log_sigma_change(lambda xs, rng: (xs - 0.5) @ slope, generations=20)
    assert growth > 0.1  # sigma grows about e^(1 / sqrt(8)) a generation, until sigma_max


def test_the_two_point_pair_follows_the_means_last_step(cliff8, drive):
    settings = replace(race_cma.PRESETS["race-cma3"], step_size="tpa")
    opt = RaceCMA(8, budget=200, seed=5, x0=cliff8.x_init, settings=settings)
    csa = RaceCMA(8, budget=200, seed=5, x0=cliff8.x_init, settings=race_cma.PRESETS["race-cma3"])
    generation = opt.lam + 1  # the mean, then lambda candidates
    assert drive(opt, cliff8, generation) == drive(csa, cliff8, generation)  # no pair yet
    asked = [r.x for r in opt.ask(generation)][1:]  # ends the first generation
    csa.ask(generation)
    sigma0 = settings.initial_sigma(8)
    assert opt.dist.sigma == sigma0 != csa.dist.sigma  # no pair, no comparison: kept
    m, step = opt.dist.m, opt.dist.last_step
    np.testing.assert_allclose(m, csa.dist.m)  # the same mean step
    ahead, behind = asked[0] - m, asked[opt.lam // 2] - m
    cos = ahead @ step / (np.linalg.norm(ahead) * np.linalg.norm(step))
    assert cos == pytest.approx(1.0)  # ahead along the mean's last step
    np.testing.assert_allclose(behind, -ahead, atol=1e-12)
    with pytest.raises(ValueError, match="step_size must be one of csa, tpa"):
        RaceCMASettings(step_size="path")


# --- the fall model read nearer the mean early in the search (race-cma4) ----------------


def test_the_lookahead_rises_from_its_start_to_the_candidate_by_the_race():
    assert race_cma.fall_lookahead(0.5, 0.0) == 0.5
    assert race_cma.fall_lookahead(0.5, 0.5) == pytest.approx(0.5 + 0.5 * 0.25)
    assert race_cma.fall_lookahead(0.5, 1.0) == 1.0
    assert race_cma.fall_lookahead(0.5, 3.0) == 1.0  # past the search (a caller asking more)
    assert race_cma.fall_lookahead(1.0, 0.3) == 1.0  # the default: at the candidate
    with pytest.raises(ValueError, match="fall_lookahead must be a number in"):
        RaceCMASettings(fall_lookahead=0.0)


def _far_walker_utility(settings, progress_trials):
    """The utility of a walking candidate far out where the window's falls lie, after
    ``progress_trials`` trials of a 200-trial run; (walker, near walker) utilities."""
    opt = RaceCMA(2, budget=200, seed=0, x0=np.full(2, 0.5), settings=settings)
    rng = np.random.default_rng(1)
    m, sigma = opt.dist.m, opt.dist.sigma
    # falls beyond +2 sigma along the first coordinate, walks inside
    xs = m + sigma * rng.uniform(-3, 3, (60, 2))
    opt.recent = [(x, 0.3 if (x - m)[0] / sigma > 2 else 1.5) for x in xs]
    opt.candidates = np.array([m + sigma * np.array([2.8, 0.0]), m + sigma * np.array([0.5, 0])])
    opt.n_told = progress_trials
    return opt.utilities(np.array([1.6, 1.5]))


def test_early_in_the_search_a_far_walker_is_penalised_less_and_at_the_race_as_before():
    early = _far_walker_utility(race_cma.PRESETS["race-cma4"], 0)
    at_candidate = _far_walker_utility(race_cma.PRESETS["race-cma3"], 0)
    assert early[0] > at_candidate[0] + 0.05  # read at 1.4 sigma, not 2.8: less fall risk
    late = _far_walker_utility(race_cma.PRESETS["race-cma4"], 160)  # the race begins
    np.testing.assert_allclose(late, _far_walker_utility(race_cma.PRESETS["race-cma3"], 160))
    assert (
        replace(race_cma.PRESETS["race-cma4"], fall_lookahead=1.0) == race_cma.PRESETS["race-cma3"]
    )


# --- a wide first step, narrowed where the candidates fall (race-cma5) ------------------


def _generations(settings, values, n=1, n_dims=8):
    """A 200-trial race-cma run through ``n`` generations; ``values(k, x, is_mean)`` is
    trial k's value."""
    opt = RaceCMA(n_dims, budget=200, seed=0, x0=np.full(n_dims, 0.5), settings=settings)
    k = 0
    for _ in range(n):
        requests = opt.ask(1000)
        for i, r in enumerate(requests):
            opt.tell(r.id, values(k, r.x, i == 0))
            k += 1
    opt.ask(1000)  # the next generation: the last one is finished
    return opt


def _as_wide_without_narrowing(settings):
    """The same search begun at the wide step as its usual first step (never narrows)."""
    return replace(settings, first_step=settings.wide_first_step, wide_first_step=None)


def test_the_step_narrows_when_the_wide_candidates_fall_and_the_mean_walks():
    wide = race_cma.PRESETS["race-cma5"]
    assert wide.wide_first_step == 0.3 and wide.first_step == 0.2
    assert replace(wide, wide_first_step=None) == race_cma.PRESETS["race-cma4"]
    start = RaceCMA(8, budget=200, seed=0, x0=np.full(8, 0.5), settings=wide)
    assert start.dist.sigma == pytest.approx(0.3 / math.sqrt(8)) and start.wide

    def edge(k, x, is_mean):  # the mean walks, every candidate falls
        return 1.5 + 0.01 * k if is_mean else 0.3 + 0.001 * k

    narrowed = _generations(wide, edge)
    twin = _generations(_as_wide_without_narrowing(wide), edge)
    assert not narrowed.wide
    assert narrowed.dist.sigma == pytest.approx(twin.dist.sigma * 0.2 / 0.3)
    np.testing.assert_array_equal(narrowed.dist.m, twin.dist.m)  # only the step changes


def test_falls_anywhere_keep_the_wide_step_and_it_is_asked_only_early():
    wide = race_cma.PRESETS["race-cma5"]

    def anywhere(k, x, is_mean):  # half the trials fall, the mean's as often
        if is_mean:  # the mean: the first of each generation of 1 + 10 trials
            falls = (k // 11) % 2 == 0
        else:
            falls = k % 2 == 1
        return 0.3 if falls else 1.5 + 0.01 * float(np.sum(x))

    for values, generations in ((anywhere, 3), (lambda k, x, m: 1.5 + float(np.sum(x)), 8)):
        kept = _generations(wide, values, generations)
        twin = _generations(_as_wide_without_narrowing(wide), values, generations)
        assert kept.dist.sigma == pytest.approx(twin.dist.sigma)
    assert kept.wide is False  # past the first six generations: no longer asked

    # a generation of falling candidates after the sixth narrows nothing
    def late_edge(k, x, is_mean):
        return 0.3 if (k > 80 and not is_mean) else 1.5 + 0.001 * k

    late = _generations(wide, late_edge, 9)
    late_twin = _generations(_as_wide_without_narrowing(wide), late_edge, 9)
    assert late.dist.sigma == pytest.approx(late_twin.dist.sigma)


def test_the_wide_start_is_checked_and_resumes_where_it_stood(cliff8, drive):
    for bad in (0.0, -0.1, math.nan, True):
        with pytest.raises(ValueError, match="wide_first_step must be"):
            RaceCMASettings(wide_first_step=bad)
    with pytest.raises(ValueError, match="narrow_at_fall_excess must be"):
        RaceCMASettings(narrow_at_fall_excess=0.0)
    with pytest.raises(ValueError, match="narrow_within_generations"):
        RaceCMASettings(narrow_within_generations=0)
    settings = race_cma.PRESETS["race-cma5"]
    opt = RaceCMA(8, budget=200, seed=3, x0=cliff8.x_init, settings=settings)
    drive(opt, cliff8, 25)
    assert opt.wide  # cliff's start is inside the stable region: no narrowing yet
    state = json.loads(json.dumps(opt.state_dict()))
    again = RaceCMA(8, budget=200, seed=3, x0=cliff8.x_init, settings=settings)
    again.load_state_dict(state)
    assert again.wide and again.dist.sigma == opt.dist.sigma
    drive(opt, cliff8, 60)
    drive(again, cliff8, 60)
    np.testing.assert_array_equal(opt.recommend().x, again.recommend().x)


# --- candidates clipped onto the box's walls (race-cma6) -------------------------------


def test_clipped_candidates_reach_the_wall_where_reflected_ones_stay_inside():
    m = np.array([0.02, 0.5, 0.98])
    dist = race_cma.Distribution.start(m, 0.1)
    reflected = dist.sample(np.random.default_rng(0), 400)
    clipped = dist.sample(np.random.default_rng(0), 400, walls="clip")
    for xs in (reflected, clipped):
        assert np.all((xs >= 0.0) & (xs <= 1.0))
    # the same draws: inside the box both rules leave a candidate where it is
    inside = np.all((clipped > 0.0) & (clipped < 1.0), axis=1)
    np.testing.assert_array_equal(reflected[inside], clipped[inside])
    # beyond a wall a clipped candidate lies on it, a reflected one never does
    on_wall = (clipped[:, 0] == 0.0) | (clipped[:, 2] == 1.0)
    assert on_wall.mean() > 0.3  # m is 0.2 sigma from two walls
    assert not np.any((reflected[:, 0] == 0.0) | (reflected[:, 2] == 1.0))
    np.testing.assert_array_equal(
        race_cma.into_box(np.array([-0.3, 0.4, 1.2]), "clip"), [0.0, 0.4, 1.0]
    )
    np.testing.assert_allclose(
        race_cma.into_box(np.array([-0.3, 0.4, 1.2]), "reflect"), [0.3, 0.4, 0.8]
    )


def test_the_wall_rule_is_checked_kept_by_race_cma6_and_changes_only_candidates_beyond_a_wall(
    drive,
):
    with pytest.raises(ValueError, match="walls must be one of reflect, clip"):
        RaceCMASettings(walls="wrap")
    six, five = race_cma.PRESETS["race-cma6"], race_cma.PRESETS["race-cma5"]
    assert replace(six, walls="reflect") == five
    # far from every wall the two rules walk the same trials
    centre = make_problem("cliff", 4)
    a = RaceCMA(4, budget=60, seed=1, x0=centre.x_init, settings=six)
    b = RaceCMA(4, budget=60, seed=1, x0=centre.x_init, settings=five)
    drive(a, centre, 30)
    drive(b, centre, 30)
    np.testing.assert_array_equal(a.recommend().x, b.recommend().x)
    # by the walls (cliff-wall's start) race-cma6's candidates reach them, race-cma5's not
    wall = make_problem("cliff-wall", 4)
    for settings, reaches in ((six, True), (five, False)):
        opt = RaceCMA(4, budget=200, seed=1, x0=wall.x_init, settings=settings)
        log = drive(opt, wall, 200)
        assert any(min(x) == 0.0 for _, x, _ in log) is reaches


# --- a shorter race at a short budget (race-cma7) --------------------------------------


def test_the_race_share_shrinks_in_proportion_below_the_full_budget():
    assert race_cma.race_share(0.2, 200, 800) == pytest.approx(0.05)
    assert race_cma.race_share(0.2, 400, 800) == pytest.approx(0.1)
    assert race_cma.race_share(0.2, 800, 800) == 0.2
    assert race_cma.race_share(0.2, 5000, 800) == 0.2  # never more than race_fraction
    assert race_cma.race_share(0.2, 10, None) == 0.2
    for bad in (0, -800, 1.5, True, "800"):
        with pytest.raises(ValueError, match="race_full_budget must be an integer >= 1"):
            RaceCMASettings(race_full_budget=bad)


@pytest.mark.parametrize(("budget", "race_trials"), [(200, 10), (400, 40), (1000, 200)])
def test_race_cma7_races_a_shorter_share_of_a_short_budget(cliff8, budget, race_trials):
    seven = race_cma.PRESETS["race-cma7"]
    assert replace(seven, race_full_budget=None) == race_cma.PRESETS["race-cma6"]
    opt = RaceCMA(8, budget=budget, seed=2, x0=cliff8.x_init, settings=seven)
    predicted = opt.race_begins()  # said before the first trial
    run(opt, cliff8, budget)
    assert opt.restarts == 0 and opt.phase == "race"
    # the race takes its share, and what is left after the last whole generation
    assert race_trials <= budget - opt.race_start_told < race_trials + opt.lam + 1
    assert predicted == opt.race_start_told


def test_race_cma7_walks_race_cma6s_trials_from_the_full_budget_on(cliff8, drive):
    six, seven = race_cma.PRESETS["race-cma6"], race_cma.PRESETS["race-cma7"]
    logs = []
    for settings in (six, seven):
        opt = RaceCMA(8, budget=800, seed=4, x0=cliff8.x_init, settings=settings)
        logs.append(drive(opt, cliff8, 800))
    assert logs[0] == logs[1]
    # below it the search walks on where race-cma6 has begun its race
    short = []
    for settings in (six, seven):
        opt = RaceCMA(8, budget=200, seed=4, x0=cliff8.x_init, settings=settings)
        drive(opt, cliff8, 200)
        short.append(opt.race_start_told)
    assert short[1] > short[0] + 20
