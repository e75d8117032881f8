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
