"""Helpers shared by the optimiser tests: driving an optimiser by hand."""

from __future__ import annotations

import numpy as np
import pytest

from gaitopt.optim.base import trial_seed


def _drive(opt, objective, n_trials, *, sizes=None, start=0):
    """Ask/tell ``n_trials`` trials; returns [(id, x tuple, value)] in asked order.

    ``sizes``: a generator of ``max_requests`` to use (random batch cuts);
    default: everything that is left. Trial k's noise comes from trial_seed(0, k).
    """
    log = []
    k = start
    while len(log) < n_trials:
        left = n_trials - len(log)
        m = left if sizes is None else min(left, int(sizes.integers(1, 40)))
        requests = opt.ask(m)
        assert 1 <= len(requests) <= m
        for r in requests:
            v = float(objective(r.x, np.random.default_rng(trial_seed(0, k))))
            opt.tell(r.id, v)
            log.append((r.id, tuple(r.x.tolist()), v))
            k += 1
    return log


@pytest.fixture
def cliff8():
    from gaitopt.optim.problems import make_problem

    return make_problem("cliff", 8)


@pytest.fixture
def drive():
    """The function :func:`_drive` (a fixture, so test modules need no imports)."""
    return _drive
