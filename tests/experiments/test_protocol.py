from __future__ import annotations

import math

import pytest

from gaitopt.experiments.protocol import summarize, top_individuals
from gaitopt.experiments.records import TrialRecord


def _trial(index: int, x: tuple[float, ...], fitness: float) -> TrialRecord:
    return TrialRecord("search", 0, x, index, {"fitness": fitness}, trial_index=index)


def test_top_individuals_by_mean_with_deterministic_ties():
    a, b, c, d = (0.1,), (0.2,), (0.3,), (0.4,)
    trials = [
        _trial(0, a, 1.0),
        _trial(1, a, 0.0),
        _trial(2, b, 0.5),
        _trial(3, c, 0.5),
        _trial(4, c, 0.5),
        _trial(5, d, 0.9),
    ]
    best = top_individuals(episode=2, trials=trials, top_k=3)
    # a, b and c all average 0.5: a and c have two samples, a came first
    assert [i.x for i in best] == [d, a, c]
    assert [i.individual for i in best] == [6, 7, 8]  # episode * K + rank
    assert best[1].episode_samples == 2 and best[2].episode_mean == 0.5
    assert len(top_individuals(0, trials, top_k=10)) == 4


def test_summary_quartiles_and_notch():
    values = [float(v) for v in range(1, 101)]
    s = summarize(values)
    assert s.n == 100 and s.median == pytest.approx(50.5)
    assert (s.q1, s.q3) == pytest.approx((25.75, 75.25))
    half = 1.57 * (75.25 - 25.75) / math.sqrt(100)
    assert (s.notch_low, s.notch_high) == pytest.approx((50.5 - half, 50.5 + half))
    assert summarize([]) is None


def test_the_common_rule_pulls_a_few_lucky_trials_back_and_trusts_many():
    import numpy as np

    from gaitopt.experiments.protocol import shrunken_best

    rng = np.random.default_rng(5)
    trials, index = [], 0
    # forty vectors of true value 1.0, three noisy trials each (sd 0.2) ...
    for j in range(40):
        for _ in range(3):
            trials.append(_trial(index, (float(j),), 1.0 + float(rng.normal(0, 0.2))))
            index += 1
    lucky = (100.0,)  # ... one of true value 1.0 whose three trials were lucky
    for v in (1.45, 1.5, 1.55):
        trials.append(_trial(index, lucky, v))
        index += 1
    steady = (200.0,)  # ... and one of true value 1.3 walked thirty times
    for _ in range(30):
        trials.append(_trial(index, steady, 1.3 + float(rng.normal(0, 0.2))))
        index += 1
    by_mean = top_individuals(0, trials, 1)[0]
    assert by_mean.x == lucky  # the highest plain mean is luck
    pick = shrunken_best(trials)
    assert pick.candidate.x == steady
    assert pick.noise_var == pytest.approx(0.04, rel=0.3)
    assert pick.prior_mean < pick.shrunken_mean < pick.candidate.mean_fitness
    # with a shrinkage weight under 1, the estimate lies between the prior and the mean
    w = pick.between_var / (pick.between_var + pick.noise_var / 30)
    assert pick.shrunken_mean == pytest.approx(
        pick.prior_mean + w * (pick.candidate.mean_fitness - pick.prior_mean)
    )


def test_the_common_rule_is_the_highest_mean_where_every_vector_has_as_many_trials():
    from gaitopt.experiments.protocol import shrunken_best

    once = [_trial(i, (float(i),), f) for i, f in enumerate([0.3, 0.9, 0.1, 0.9])]
    pick = shrunken_best(once)  # no vector walked twice: no noise known, no shrinking
    assert pick.noise_var == 0.0 and pick.candidate.x == (1.0,)  # ties: the earlier
    assert pick.shrunken_mean == 0.9
    thrice = [
        _trial(3 * j + k, (float(j),), f + 0.01 * k)
        for j, f in enumerate([0.2, 0.7, 0.5])
        for k in range(3)
    ]
    assert shrunken_best(thrice).candidate.x == top_individuals(0, thrice, 1)[0].x
    assert shrunken_best([]) is None
