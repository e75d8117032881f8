"""The synthetic problems: known optima, and noisy trials whose mean is the noise-free value."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from gaitopt.optim.problems import Cliff, ShapedCliff, make_problem, problem_names


def test_known_optima():
    assert make_problem("sphere", 5).value(make_problem("sphere", 5).optimum) == 0.0
    assert make_problem("rosenbrock", 5).value(np.full(5, 0.75)) == pytest.approx(0.0)
    r = make_problem("rastrigin", 5)
    assert r.value(r.optimum) == pytest.approx(0.0)
    assert r.value(r.optimum + 0.05) < -10
    p = make_problem("plateau", 5)
    assert p.value(p.optimum) == 1.0


def _spread_floor(prob, x) -> float:
    """A lower bound on the sd of one trial at ``x`` that 4000 samples may not show: for a
    cliff, the part the walk-or-fall draw alone gives (law of total variance),
    sqrt(p (1 - p)) |mean walk - mean fall|; a walk one time in a million moves the mean
    without ever being drawn. 0 for the other problems."""
    if not isinstance(prob, Cliff):
        return 0.0
    p, speed, reach = prob._parts(x)
    return math.sqrt(p * (1.0 - p)) * abs(1.0 + speed - 0.5 * speed * reach)


@pytest.mark.parametrize("name", problem_names())
def test_noisy_mean_is_noise_free_value(name):
    prob = make_problem(name, 8)
    rng = np.random.default_rng(0)
    for x in (prob.x_init, rng.uniform(size=8)):
        samples = np.array([prob(x, rng) for _ in range(4000)])
        sd = max(samples.std(), _spread_floor(prob, x), 1e-12)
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


def test_a_shaped_cliff_at_its_defaults_is_the_cliff():
    from gaitopt.optim.problems import ShapedCliff

    rng = np.random.default_rng(3)
    plain, shaped = Cliff(8), ShapedCliff(8)
    for x in rng.uniform(0.3, 0.7, (20, 8)):
        assert shaped.value(x) == pytest.approx(plain.value(x))


def test_the_ellipse_is_long_along_its_first_axis_and_short_along_its_last():
    from gaitopt.optim.problems import _rotation

    prob = make_problem("cliff-ellipse", 8)
    q = _rotation(8)
    np.testing.assert_allclose(q.T @ q, np.eye(8), atol=1e-12)
    long_axis, short_axis = q[:, 0], q[:, -1]
    # 0.2 from the start: inside along the long semi-axis (0.35), outside along the
    # short one (0.35 / 4)
    assert prob._parts(prob.x_init + 0.2 * long_axis)[0] < 0.01
    assert prob._parts(prob.x_init + 0.2 * short_axis)[0] > 0.99


def test_the_second_basin_is_stable_and_holds_the_fast_gaits():
    prob = make_problem("cliff-two-basins", 8)
    centre = prob.x_init + prob.basin_distance * prob.basin_direction
    assert prob._parts(centre)[0] < 0.01  # stable
    far_side = centre + 0.5 * prob.radius * prob.basin_direction
    assert prob.value(far_side) > prob.value(prob.x_init) + 0.3


def test_heavy_tailed_noise_has_far_more_outliers_than_gaussian():
    heavy = make_problem("cliff-heavy-tail", 8)
    rng = np.random.default_rng(5)
    x = heavy.x_init  # stable: every trial walks
    noise = np.array([heavy(x, rng) for _ in range(4000)]) - heavy.value(x)
    # Student t with 2 degrees of freedom: P(|T| > 5) = 1 - 5 / sqrt(27), about 0.038;
    # a Gaussian's is 6e-7
    outliers = np.mean(np.abs(noise) > 5 * heavy.noise_sd)
    assert 0.02 < outliers < 0.06
    assert abs(np.median(noise)) < 0.01


def test_the_held_out_problems_are_known_by_name():
    from gaitopt.optim.problems import (
        EIGHTH_HELD_OUT,
        ELEVENTH_HELD_OUT,
        FIFTEENTH_HELD_OUT,
        FIFTH_HELD_OUT,
        FOURTEENTH_HELD_OUT,
        FOURTH_HELD_OUT,
        HELD_OUT,
        NINTH_HELD_OUT,
        SECOND_HELD_OUT,
        SEVENTEENTH_HELD_OUT,
        SEVENTH_HELD_OUT,
        SIXTEENTH_HELD_OUT,
        SIXTH_HELD_OUT,
        TENTH_HELD_OUT,
        THIRD_HELD_OUT,
        THIRTEENTH_HELD_OUT,
        TWELFTH_HELD_OUT,
        held_out_names,
    )

    suites = [
        *HELD_OUT, *SECOND_HELD_OUT, *THIRD_HELD_OUT, *FOURTH_HELD_OUT, *FIFTH_HELD_OUT,
        *SIXTH_HELD_OUT, *SEVENTH_HELD_OUT, *EIGHTH_HELD_OUT, *NINTH_HELD_OUT,
        *TENTH_HELD_OUT, *ELEVENTH_HELD_OUT, *TWELFTH_HELD_OUT, *THIRTEENTH_HELD_OUT,
        *FOURTEENTH_HELD_OUT, *FIFTEENTH_HELD_OUT, *SIXTEENTH_HELD_OUT,
        *SEVENTEENTH_HELD_OUT,
    ]  # fmt: skip
    assert held_out_names() == suites and len(set(suites)) == len(suites)
    assert problem_names()[-len(suites) :] == suites  # the suites last, in their order
    with pytest.raises(ValueError, match="cliff-ellipse"):
        make_problem("no-such-problem", 4)


def test_skewed_noise_has_mean_zero_and_a_long_lower_tail():
    prob = make_problem("cliff-skewed", 8)
    rng = np.random.default_rng(7)
    x = prob.x_init  # stable: every trial walks
    noise = np.array([prob(x, rng) for _ in range(20000)]) - prob.value(x)
    assert abs(noise.mean()) < 0.005
    assert noise.std() == pytest.approx(prob.noise_sd, rel=0.05)
    # skewness -2 / sqrt(k) = -4: the median lies above the mean, the far tail below
    assert np.median(noise) > 0.03
    assert np.mean(noise < -3 * prob.noise_sd) > 5 * np.mean(noise > 3 * prob.noise_sd)


def test_speed_noise_grows_with_the_speed():
    prob = make_problem("cliff-speed-noise", 8)
    rng = np.random.default_rng(8)
    slow = prob.x_init
    fast = prob.x_init + 0.35 * prob.direction  # inside the stable ball, nearer the peak
    assert prob._parts(fast)[0] < 0.01 and prob._parts(fast)[1] > prob._parts(slow)[1] + 0.3
    sd_slow = np.std([prob(slow, rng) for _ in range(4000)])
    sd_fast = np.std([prob(fast, rng) for _ in range(4000)])
    assert sd_fast > sd_slow * 1.4


def test_the_near_cliff_has_its_fast_gaits_close_to_the_start():
    prob = make_problem("cliff-near", 8)
    best_t = max(
        np.linspace(0, 0.5, 101), key=lambda t: prob.value(prob.x_init + t * prob.direction)
    )
    assert 0.1 < best_t < prob.radius
    assert prob._parts(prob.x_init + 0.3 * prob.direction)[0] > 0.95  # 0.3 out: falls


def test_the_ridge_peaks_at_its_centre_and_never_falls():
    prob = make_problem("ridge-noisy", 8)
    assert prob.value(prob.optimum) == pytest.approx(2.25)
    rng = np.random.default_rng(9)
    xs = rng.uniform(0, 1, (200, 8))
    assert all(prob(x, rng) > 1.0 for x in xs)
    assert all(prob.value(x) < 2.25 for x in xs)
    assert np.linalg.norm(prob.optimum - prob.x_init) == pytest.approx(prob.centre_distance)


def test_the_later_held_out_suites_are_made_by_name():
    from gaitopt.optim.problems import LATER_HELD_OUT

    assert len(LATER_HELD_OUT) == 16
    for suite in LATER_HELD_OUT:
        for name, (cls, settings) in suite.items():
            prob = make_problem(name, 4)
            assert type(prob) is cls and prob.n_dims == 4
            assert all(getattr(prob, k) == v for k, v in settings.items())


def test_stumbles_fall_even_at_the_start_and_lower_its_value():
    prob = make_problem("cliff-stumbles", 8)
    sure = Cliff(8)  # the same cliff without stumbles
    rng = np.random.default_rng(10)
    x = prob.x_init  # deep inside the stable ball
    falls = np.mean([prob(x, rng) < 1.0 for _ in range(8000)])
    assert falls == pytest.approx(prob.stumble_rate, abs=0.015)
    assert sure._parts(x)[0] < 1e-6
    assert prob.value(x) < sure.value(x) - 0.1


def test_the_far_cliff_puts_its_best_gaits_far_from_the_start():
    prob = make_problem("cliff-far", 8)
    ts = np.linspace(0, 1.0, 201)
    best_t = max(ts, key=lambda t: prob.value(np.clip(prob.x_init + t * prob.direction, 0, 1)))
    assert best_t > 0.5  # ten steps of race-cma's first 0.05 from the start
    assert prob.value(prob.x_init + best_t * prob.direction) > prob.value(prob.x_init) + 0.4


def test_inactive_coordinates_change_nothing():
    prob = make_problem("cliff-few-active", 8)
    assert prob.active.tolist() == [True] * 4 + [False] * 4
    rng = np.random.default_rng(11)
    for _ in range(20):
        x = rng.uniform(0, 1, 8)
        y = x.copy()
        y[4:] = rng.uniform(0, 1, 4)
        assert prob.value(x) == prob.value(y)
    assert np.all(prob.direction[4:] == 0) and np.all(prob.peak[4:] == prob.x_init[4:])
    # and with no inactive share the problem is Cliff's, bit for bit
    x = rng.uniform(0, 1, 8)
    assert make_problem("cliff-ellipse", 8).inactive_share == 0
    assert type(prob)(8).value(x) == Cliff(8).value(x)


def test_the_loud_ridge_has_twice_the_noise_and_the_same_bump():
    loud, quiet = make_problem("ridge-loud", 8), make_problem("ridge-noisy", 8)
    assert loud.noise_sd == pytest.approx(2 * quiet.noise_sd)
    x = loud.x_init
    assert loud.value(x) == quiet.value(x)
    rng = np.random.default_rng(12)
    assert np.std([loud(x, rng) for _ in range(4000)]) == pytest.approx(0.1, rel=0.06)


def _best_along_direction(prob) -> tuple[float, float]:
    """(t, value) of the best noise-free value on the ray x_init + t direction, t in [0, 1]."""
    ts = np.linspace(0, 1.0, 201)
    values = [prob.value(np.clip(prob.x_init + t * prob.direction, 0, 1)) for t in ts]
    return float(ts[int(np.argmax(values))]), max(values)


def test_the_narrow_peak_lies_at_the_edge_and_is_narrow():
    prob = make_problem("cliff-narrow", 8)
    t, best = _best_along_direction(prob)
    assert 0.3 < t < prob.radius and best > prob.value(prob.x_init) + 0.6
    aside = prob.x_init + t * prob.direction + 0.25 * _unit_perpendicular(prob)
    assert prob.value(aside) < best - 0.3  # a quarter off the ray loses most of the speed


def _unit_perpendicular(prob) -> np.ndarray:
    d = prob.basin_direction - (prob.basin_direction @ prob.direction) * prob.direction
    return d / np.linalg.norm(d)


def test_the_soft_edge_spreads_the_falls_over_a_wide_band():
    soft, sharp = make_problem("cliff-soft-edge", 8), Cliff(8)
    inside = soft.x_init + 0.35 * soft.direction  # 0.15 inside the edge
    assert sharp._parts(inside)[0] < 0.01
    assert 0.1 < soft._parts(inside)[0] < 0.3
    t, _ = _best_along_direction(soft)
    assert t < soft.radius - 0.1  # the best gaits keep away from the edge


def test_the_wall_start_lies_near_the_lower_walls():
    prob = make_problem("cliff-wall", 8)
    assert prob.x_init.min() < 0.12 and prob.x_init.max() < 0.3
    assert prob.value(prob.x_init) == pytest.approx(Cliff(8).value(Cliff(8).x_init))
    rng = np.random.default_rng(14)
    steps = prob.x_init + 0.1 * rng.standard_normal((2000, 8))  # steps of sd 0.1
    assert np.mean(np.any(steps < 0, axis=1)) > 0.3  # a third of them cross a wall


def test_stepped_speed_is_flat_between_its_levels():
    prob = make_problem("cliff-steps", 8)
    exact = ShapedCliff(8)  # the same cliff, exact speed
    rng = np.random.default_rng(13)
    for _ in range(50):
        x = np.clip(prob.x_init + rng.uniform(-0.2, 0.2, 8), 0, 1)
        speed, exact_speed = prob._parts(x)[1], exact._parts(x)[1]
        assert speed * prob.speed_levels == pytest.approx(round(speed * prob.speed_levels))
        assert exact_speed - 1 / prob.speed_levels < speed <= exact_speed


def test_the_loud_cliff_has_three_times_the_noise_and_the_same_value():
    loud, quiet = make_problem("cliff-loud", 8), Cliff(8)
    x = loud.x_init + 0.3 * loud.direction  # inside the stable ball
    assert loud.value(x) == quiet.value(x)
    rng = np.random.default_rng(15)
    sd = np.std([loud(x, rng) for _ in range(4000)])
    assert sd == pytest.approx(3 * quiet.noise_sd, rel=0.06)


def test_the_edge_start_falls_in_a_third_of_its_trials_and_the_centre_does_not():
    prob = make_problem("cliff-start-edge", 8)
    assert np.linalg.norm(prob.x_init - prob.centre) == pytest.approx(prob.start_offset)
    assert abs(prob.offset_direction @ prob.direction) < 1e-12  # aside, not towards the peak
    rng = np.random.default_rng(16)
    falls = np.mean([prob(prob.x_init, rng) < 1.0 for _ in range(4000)])
    assert 0.25 < falls < 0.42
    assert prob._parts(prob.centre)[0] < 1e-6
    # the region and the peak are Cliff's: the best gait is where Cliff's is
    cliff = Cliff(8)
    best = cliff.x_init + 0.4 * cliff.direction
    assert prob.value(best) == pytest.approx(cliff.value(best))
    assert prob.value(best) > prob.value(prob.x_init) + 0.5


def test_the_scaled_cliff_squeezes_its_later_coordinates():
    prob = make_problem("cliff-scaled", 8)
    assert prob.sensitivities[0] == 1.0 and prob.sensitivities[-1] == pytest.approx(4.0)
    assert np.all(np.diff(prob.sensitivities) > 0)
    assert prob.value(prob.x_init) == Cliff(8).value(Cliff(8).x_init)

    def stable_reach(axis: int) -> float:
        """How far the start may move along one coordinate before it falls half the time."""
        e = np.eye(8)[axis]
        ts = np.linspace(0, 0.6, 601)
        return float(ts[np.argmax([prob._parts(prob.x_init + t * e)[0] > 0.5 for t in ts])])

    assert stable_reach(0) == pytest.approx(4 * stable_reach(7), abs=0.004)
    assert stable_reach(0) == pytest.approx(prob.radius, abs=0.002)


def test_the_inner_peak_lies_well_inside_the_stable_region():
    prob = make_problem("cliff-inner-peak", 8)
    t, best = _best_along_direction(prob)
    assert t < prob.radius - 0.15 and prob._parts(prob.x_init + t * prob.direction)[0] < 0.01
    assert best > prob.value(prob.x_init) + 0.3
    edge = prob.x_init + (prob.radius - 0.03) * prob.direction
    assert prob.value(edge) < best - 0.15  # nothing to gain near the edge


def test_the_fifth_suites_fields_change_nothing_at_their_defaults():
    rng = np.random.default_rng(17)
    for _ in range(20):
        x = rng.uniform(0, 1, 8)
        assert ShapedCliff(8, start_offset=0.0, sensitivity_ratio=1.0).value(x) == Cliff(8).value(x)
    assert np.array_equal(ShapedCliff(8).x_init, Cliff(8).x_init)


def test_the_decoy_is_a_lower_local_optimum_near_the_start():
    prob = make_problem("cliff-decoy", 8)
    decoy = prob.value(prob.decoy)
    assert np.linalg.norm(prob.decoy - prob.x_init) == pytest.approx(prob.decoy_distance)
    assert decoy > prob.value(prob.x_init) + 0.25
    rng = np.random.default_rng(18)
    for _ in range(50):  # every small step from the decoy is downhill
        step = rng.standard_normal(8)
        assert prob.value(prob.decoy + 0.03 * step / np.linalg.norm(step)) < decoy
    _, best = _best_along_direction(prob)
    assert best > decoy + 0.05  # the best gaits lie elsewhere
    assert ShapedCliff(8).value(prob.decoy) < decoy - 0.2  # without the decoy: no bump


def test_the_sixth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    far, stumbles = make_problem("cliff-far", 8), make_problem("cliff-stumbles", 8)
    both = make_problem("cliff-far-stumbles", 8)
    assert (both.radius, both.peak_distance, both.speed_width) == (
        far.radius, far.peak_distance, far.speed_width,
    )  # fmt: skip
    assert 0 < both.stumble_rate < stumbles.stumble_rate
    rng = np.random.default_rng(19)
    falls = np.mean([both(both.x_init, rng) < 1.0 for _ in range(4000)])
    assert falls == pytest.approx(both.stumble_rate, abs=0.015)
    soft = make_problem("cliff-scaled-soft", 8)
    assert soft.edge == make_problem("cliff-soft-edge", 8).edge and soft.sensitivity_ratio == 3.0
    edge = make_problem("cliff-edge-loud", 8)
    falls = np.mean([edge(edge.x_init, rng) < 1.0 for _ in range(4000)])
    assert 0.1 < falls < 0.25 and edge.noise_sd == 2 * Cliff(8).noise_sd


def test_the_decoy_changes_nothing_at_its_default():
    rng = np.random.default_rng(20)
    for _ in range(20):
        x = rng.uniform(0, 1, 8)
        assert ShapedCliff(8, decoy_height=0.0).value(x) == Cliff(8).value(x)


def test_glitches_are_rare_lucky_outliers_counted_in_the_value():
    prob = make_problem("cliff-glitches", 8)
    plain = ShapedCliff(8)
    x = prob.x_init  # stable: every trial walks
    rng = np.random.default_rng(21)
    trials = np.array([prob(x, rng) for _ in range(8000)])
    walk = 1.0 + prob._parts(x)[1]
    high = np.mean(trials > walk + 0.5 * prob.glitch_size)  # 10 sd above the walk
    assert high == pytest.approx(prob.glitch_rate, abs=0.01)
    assert prob.value(x) == pytest.approx(plain.value(x) + prob.glitch_rate * prob.glitch_size)
    far = x + 0.8 * prob.direction  # almost always falls: a fall is never glitched
    assert 0 < prob.value(far) - plain.value(far) < 0.001 * prob.glitch_rate * prob.glitch_size
    rng = np.random.default_rng(22)
    for _ in range(20):  # at its default, nothing changes
        x = rng.uniform(0, 1, 8)
        assert ShapedCliff(8, glitch_rate=0.0).value(x) == Cliff(8).value(x)


def test_the_seventh_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    def settings(name, keys):
        prob = make_problem(name, 8)
        return tuple(getattr(prob, k) for k in keys)

    shape = ("radius", "peak_distance", "speed_width")
    assert settings("cliff-far-loud", shape) == settings("cliff-far", shape)
    assert make_problem("cliff-far-loud", 8).noise_sd == 2 * Cliff(8).noise_sd
    ellipse = ("axes_ratio", "radius")
    assert settings("cliff-ellipse-stumbles", ellipse) == settings("cliff-ellipse", ellipse)
    assert make_problem("cliff-ellipse-stumbles", 8).stumble_rate == 0.1
    basins = ("second_basin", "radius")
    assert settings("cliff-basins-loud", basins) == settings("cliff-two-basins", basins)
    assert make_problem("cliff-basins-loud", 8).noise_sd == 2 * Cliff(8).noise_sd


def test_the_neck_between_the_basins_falls_on_the_way_to_the_fast_gaits():
    prob = make_problem("cliff-basins-neck", 8)
    ts = np.linspace(0.0, 1.0, 201)
    way = [prob.value(prob.x_init + t * prob.basin_direction) for t in ts]
    best = int(np.argmax(way))
    assert way[best] > prob.value(prob.x_init) + 0.5  # the fast gaits beyond the neck
    assert min(way[:best]) < 1.0  # through the neck, where about a third of trials fall
    wide = make_problem("cliff-two-basins", 8)  # the first suite's basins overlap widely
    wide_way = [wide.value(wide.x_init + t * wide.basin_direction) for t in ts]
    assert min(wide_way[: int(np.argmax(wide_way))]) > 1.0


def test_the_far_ridge_has_its_top_further_from_the_start():
    far, near = make_problem("ridge-far", 8), make_problem("ridge-noisy", 8)
    assert np.linalg.norm(far.optimum - far.x_init) > np.linalg.norm(near.optimum - near.x_init)
    assert far.value(far.optimum) == near.value(near.optimum)
    assert far.value(far.x_init) < near.value(near.x_init) - 0.05


def test_the_eighth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    shape = ("radius", "peak_distance", "speed_width")
    near, both = make_problem("cliff-near", 8), make_problem("cliff-near-stumbles", 8)
    assert tuple(getattr(both, k) for k in shape) == tuple(getattr(near, k) for k in shape)
    assert both.stumble_rate == 0.1
    mixed = make_problem("cliff-glitches-stumbles", 8)
    assert mixed.glitch_rate == make_problem("cliff-glitches", 8).glitch_rate
    assert mixed.stumble_rate == 0.1


def _same(name, earlier, keys):
    """Whether problem ``name`` has the settings ``keys`` of problem ``earlier`` (N = 8)."""
    a, b = make_problem(name, 8), make_problem(earlier, 8)
    return all(getattr(a, k) == getattr(b, k) for k in keys)


def test_the_ninth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    assert _same("cliff-soft-stumbles", "cliff-soft-edge", ["edge"])
    assert make_problem("cliff-soft-stumbles", 8).stumble_rate == 0.1
    assert _same("cliff-narrow-loud", "cliff-narrow", ["peak_distance", "speed_width"])
    assert make_problem("cliff-narrow-loud", 8).noise_sd == 2 * Cliff(8).noise_sd
    assert _same("cliff-wall-skewed", "cliff-wall", ["start_shift"])
    assert _same("cliff-wall-skewed", "cliff-skewed", ["skew_shape", "noise_sd"])
    assert _same("cliff-decoy-far", "cliff-decoy", ["decoy_height", "decoy_distance"])
    assert _same("cliff-decoy-far", "cliff-far", ["radius", "peak_distance", "speed_width"])
    prob = make_problem("cliff-decoy-far", 8)
    _, best = _best_along_direction(prob)
    assert prob.value(prob.x_init) < prob.value(prob.decoy) < best  # a local optimum


def test_risky_speed_trips_fast_gaits_more_and_moves_the_best_gait_inwards():
    prob = make_problem("cliff-risky-speed", 8)
    plain = Cliff(8)
    inside = prob.x_init + 0.25 * prob.direction  # stable for the plain cliff
    assert plain._parts(inside)[0] < 1e-3
    rng = np.random.default_rng(23)
    for x in (prob.x_init, inside):  # trips where the plain cliff never falls
        speed = prob._parts(x)[1]
        falls = np.mean([prob(x, rng) < 1.0 for _ in range(8000)])
        assert falls == pytest.approx(prob.stumble_at_peak * speed**2, abs=0.015)
    assert prob._parts(inside)[0] > prob._parts(prob.x_init)[0] + 0.1  # faster: riskier
    t_risky, best_risky = _best_along_direction(prob)
    t_plain, _ = _best_along_direction(plain)
    assert t_risky < t_plain - 0.05  # the best gait in expectation is a slower one
    plain_best = prob.value(prob.x_init + t_plain * prob.direction)
    assert plain_best < best_risky - 0.02  # and the plain cliff's best costs here
    rng = np.random.default_rng(24)
    for _ in range(20):  # at its default, nothing changes
        x = rng.uniform(0, 1, 8)
        assert ShapedCliff(8, stumble_at_peak=0.0).value(x) == Cliff(8).value(x)


def test_the_tenth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    assert _same("cliff-far-tail", "cliff-far", ["radius", "peak_distance", "speed_width"])
    assert _same("cliff-far-tail", "cliff-heavy-tail", ["tail_df", "noise_sd"])
    assert _same("cliff-scaled-stumbles", "cliff-scaled", ["sensitivity_ratio"])
    assert _same("cliff-edge-stumbles", "cliff-start-edge", ["start_offset"])
    for name in ("cliff-scaled-stumbles", "cliff-edge-stumbles"):
        assert make_problem(name, 8).stumble_rate == 0.1


def test_the_eleventh_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    far = ["radius", "peak_distance", "speed_width"]
    assert _same("cliff-far-offset", "cliff-far", far)
    assert make_problem("cliff-far-offset", 8).start_offset == 0.6
    assert _same("cliff-far-speed-noise", "cliff-far", far)
    assert _same("cliff-far-speed-noise", "cliff-speed-noise", ["noise_sd", "noise_per_speed"])
    assert _same("cliff-near-tail", "cliff-near", far)
    assert _same("cliff-near-tail", "cliff-heavy-tail", ["tail_df", "noise_sd"])
    assert _same("ridge-far-loud", "ridge-far", ["centre_distance"])
    assert _same("ridge-far-loud", "ridge-loud", ["noise_sd"])


@pytest.mark.parametrize("n_dims", [4, 8, 16])
def test_the_far_optimum_with_an_offset_start_falls_a_wide_step_sideways(n_dims):
    prob = make_problem("cliff-far-offset", n_dims)
    x = prob.x_init
    assert prob._parts(x)[0] < 0.01  # the start walks
    sideways = np.clip(x + 0.3 * prob.offset_direction, 0.0, 1.0)
    assert prob._parts(sideways)[0] > 0.5  # a step of 0.3 towards the edge mostly falls
    # the gain lies far from the start: on the region's ray along the speed's direction
    ts = np.linspace(0.0, 1.0, 201)
    best = max(prob.value(np.clip(prob.centre + t * prob.direction, 0, 1)) for t in ts)
    assert best > prob.value(x) + 0.5
    assert best == pytest.approx(max(_best_along_direction(make_problem("cliff-far", n_dims))))


def test_the_twelfth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    far = ["radius", "peak_distance", "speed_width"]
    for name in ("cliff-far-skewed", "cliff-far-scaled", "cliff-far-risky"):
        assert _same(name, "cliff-far", far), name
    assert _same("cliff-far-skewed", "cliff-skewed", ["skew_shape", "noise_sd"])
    assert _same("cliff-far-scaled", "cliff-scaled", ["sensitivity_ratio"])
    assert _same("cliff-far-risky", "cliff-risky-speed", ["stumble_at_peak"])
    assert _same("cliff-near-loud", "cliff-near", far)
    assert _same("cliff-near-loud", "cliff-loud", ["noise_sd"])


def test_the_thirteenth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    far = ["radius", "peak_distance", "speed_width"]
    for name in ("cliff-far-ellipse", "cliff-far-few-active"):
        assert _same(name, "cliff-far", far), name
    assert _same("cliff-far-ellipse", "cliff-ellipse", ["axes_ratio"])
    assert _same("cliff-far-few-active", "cliff-few-active", ["inactive_share"])
    assert _same("cliff-wall-stumbles", "cliff-wall", ["start_shift"])
    assert make_problem("cliff-wall-stumbles", 8).stumble_rate == 0.1
    assert _same("cliff-decoy-loud", "cliff-decoy", ["decoy_height", "decoy_distance"])
    assert make_problem("cliff-decoy-loud", 8).noise_sd == 0.1


@pytest.mark.parametrize("n_dims", [4, 8, 16])
def test_the_far_ellipse_has_its_best_gaits_at_the_thin_regions_edge(n_dims):
    prob = make_problem("cliff-far-ellipse", n_dims)
    far = make_problem("cliff-far", n_dims)
    # along the speed's direction the thin region ends well before the far optimum's
    # ball does: the ray falls where cliff-far's still walks
    ts = np.linspace(0.0, 1.0, 201)
    ray = [np.clip(prob.x_init + t * prob.direction, 0, 1) for t in ts]
    last_walk = max(t for t, x in zip(ts, ray, strict=True) if prob._parts(x)[0] < 0.5)
    last_walk_far = max(t for t, x in zip(ts, ray, strict=True) if far._parts(x)[0] < 0.5)
    assert last_walk < last_walk_far - 0.1
    # still something to gain inside it
    assert max(prob.value(x) for x in ray) > prob.value(prob.x_init) + 0.1


def test_the_fourteenth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    far = ["radius", "peak_distance", "speed_width"]
    assert _same("cliff-wall-far", "cliff-far", far)
    for name in ("cliff-wall-far", "cliff-wall-loud"):
        assert _same(name, "cliff-wall", ["start_shift"]), name
    assert _same("cliff-wall-loud", "cliff-loud", ["noise_sd"])
    assert _same("cliff-near-skewed", "cliff-near", far)
    assert _same("cliff-near-skewed", "cliff-skewed", ["skew_shape", "noise_sd"])
    assert _same("cliff-few-active-stumbles", "cliff-few-active", ["inactive_share"])
    assert make_problem("cliff-few-active-stumbles", 8).stumble_rate == 0.1


def test_the_fifteenth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    far = ["radius", "peak_distance", "speed_width"]
    assert _same("cliff-far-glitches", "cliff-far", far)
    assert _same("cliff-far-glitches", "cliff-glitches", ["glitch_rate"])
    noise = ["noise_sd", "noise_per_speed"]
    assert _same("cliff-speed-noise-stumbles", "cliff-speed-noise", noise)
    for name in ("cliff-speed-noise-stumbles", "cliff-decoy-stumbles"):
        assert make_problem(name, 8).stumble_rate == 0.1, name
    assert _same("cliff-loud-tail", "cliff-heavy-tail", ["tail_df"])
    assert _same("cliff-loud-tail", "cliff-loud", ["noise_sd"])
    assert _same("cliff-decoy-stumbles", "cliff-decoy", ["decoy_height"])


def test_the_sixteenth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    narrow = ["peak_distance", "speed_width"]
    assert _same("cliff-narrow-stumbles", "cliff-narrow", narrow)
    assert make_problem("cliff-narrow-stumbles", 8).stumble_rate == 0.1
    assert _same("cliff-glitches-loud", "cliff-glitches", ["glitch_rate"])
    assert _same("cliff-glitches-loud", "cliff-loud", ["noise_sd"])
    assert _same("cliff-inner-tail", "cliff-inner-peak", narrow)
    assert _same("cliff-inner-tail", "cliff-heavy-tail", ["tail_df", "noise_sd"])
    assert _same("cliff-far-soft-edge", "cliff-far", ["radius", *narrow])
    assert _same("cliff-far-soft-edge", "cliff-soft-edge", ["edge"])


def test_the_seventeenth_suites_pairs_of_difficulties_are_the_earlier_problems_settings():
    assert _same("cliff-far-louder", "cliff-far", ["radius", "peak_distance", "speed_width"])
    assert _same("cliff-far-louder", "cliff-loud", ["noise_sd"])
    assert _same("cliff-skewed-stumbles", "cliff-skewed", ["skew_shape", "noise_sd"])
    assert make_problem("cliff-skewed-stumbles", 8).stumble_rate == 0.1
    noise = ["noise_sd", "noise_per_speed"]
    assert _same("cliff-speed-noise-glitches", "cliff-speed-noise", noise)
    assert _same("cliff-speed-noise-glitches", "cliff-glitches", ["glitch_rate"])
    assert _same("cliff-stumbles-loud", "cliff-stumbles", ["stumble_rate"])
    assert _same("cliff-stumbles-loud", "ridge-loud", ["noise_sd"])


@pytest.mark.parametrize("n_dims", [4, 8, 16])
def test_the_inner_peak_under_heavy_tails_has_its_best_gait_inside_the_stable_region(n_dims):
    prob = make_problem("cliff-inner-tail", n_dims)
    t, best = _best_along_direction(prob)
    assert t < prob.radius - 0.1 and best > prob.value(prob.x_init) + 0.2
    assert prob._parts(np.clip(prob.x_init + t * prob.direction, 0, 1))[0] < 0.01


@pytest.mark.parametrize("name", ["cliff-far-glitches", "cliff-speed-noise-stumbles"])
@pytest.mark.parametrize("n_dims", [4, 8, 16])
def test_the_fifteenth_suites_best_gaits_lie_away_from_the_walls(name, n_dims):
    """Aimed where race-cma6 walks race-cma5's trials: along the speed direction the
    best noise-free value lies well inside the box."""
    prob = make_problem(name, n_dims)
    ts = np.linspace(0.0, 1.5, 301)
    inside = [t for t in ts if np.all(np.abs(prob.x_init + t * prob.direction - 0.5) < 0.5)]
    best = max(inside, key=lambda t: prob.value(prob.x_init + t * prob.direction))
    x = prob.x_init + best * prob.direction
    assert min(x.min(), 1 - x.max()) > 0.05 and best < inside[-1]
    assert prob.value(x) > prob.value(prob.x_init) + 0.2


@pytest.mark.parametrize("n_dims", [4, 8, 16])
def test_the_far_optimum_by_the_walls_lies_beyond_them(n_dims):
    prob = make_problem("cliff-wall-far", n_dims)
    peak = prob.x_init + prob.peak_distance * prob.direction
    assert peak.min() < 0.0  # the fastest gait is outside the box
    # so the best gaits in the box lie on a wall: clipping the ray there beats stopping short
    ts = np.linspace(0.0, 1.0, 201)
    ray = [np.clip(prob.x_init + t * prob.direction, 0, 1) for t in ts]
    best = max(ray, key=prob.value)
    assert best.min() == 0.0 and prob.value(best) > prob.value(prob.x_init) + 0.2
