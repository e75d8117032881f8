from __future__ import annotations

import numpy as np
import pytest

from gaitopt.experiments.engine import Engine, RunPlan
from gaitopt.experiments.executors import ProcessExecutor, SerialExecutor
from gaitopt.experiments.opening import open_store

from .helpers import NoisySphere, Stop, StopAfter, tiny_config, tiny_factory


def _dump(db):
    with open_store(db) as store:
        rows = [
            (
                t["run"],
                t["phase"],
                t["episode"],
                t["trial_index"],
                t["individual"],
                t["repetition"],
                t["x"],
                t["seed"],
                t["fitness"],
            )
            for t in store.iter_trials()
        ]
        inds = [store.individuals(r.name) for r in store.runs()]
    return rows, inds


def _play(db, executor, plans):
    with open_store(db) as store:
        Engine(store, executor, plans, optimizer_factory=tiny_factory).run()


def test_protocol_counts(tmp_path):
    config = tiny_config()
    plan = RunPlan("tiny", config, "test", NoisySphere())
    _play(tmp_path / "a.sqlite", SerialExecutor(), [plan])
    rows, inds = _dump(tmp_path / "a.sqlite")
    search = [r for r in rows if r[1] == "search"]
    reeval = [r for r in rows if r[1] == "reeval"]
    assert len(search) == 2 * 24
    assert len(inds[0]) == 2 * 3
    assert len(reeval) == 2 * 3 * 2
    assert len({r[7] for r in rows}) == len(rows)  # all seeds distinct


def test_resume_from_partial_store_gives_same_trials(tmp_path):
    plans = [
        RunPlan("tiny", tiny_config(), "test", NoisySphere()),
        RunPlan("tiny2", tiny_config("tiny2"), "test", NoisySphere()),
    ]
    _play(tmp_path / "full.sqlite", SerialExecutor(), plans)

    for n in (5, 17, 20, 30):
        with pytest.raises(Stop):
            _play(tmp_path / "part.sqlite", StopAfter(n), plans)
    _play(tmp_path / "part.sqlite", SerialExecutor(), plans)
    assert _dump(tmp_path / "part.sqlite") == _dump(tmp_path / "full.sqlite")


def test_same_results_with_one_and_two_workers(tmp_path):
    plans = [RunPlan("tiny", tiny_config(), "test", NoisySphere())]
    _play(tmp_path / "one.sqlite", SerialExecutor(), plans)
    _play(tmp_path / "two.sqlite", ProcessExecutor(2), plans)
    assert _dump(tmp_path / "one.sqlite") == _dump(tmp_path / "two.sqlite")


def test_replay_with_a_changed_optimizer_is_refused(tmp_path):
    from gaitopt.experiments.engine import ReplayError

    from .helpers import TinyOptimizer

    plans = [RunPlan("tiny", tiny_config(), "test", NoisySphere())]
    _play(
        tmp_path / "a.sqlite",
        SerialExecutor(),
        [RunPlan("tiny", tiny_config(episodes=1), "test", NoisySphere())],
    )

    def other(config, episode):
        return TinyOptimizer(config.n_dims, 12345, config.budget_trials)

    with open_store(tmp_path / "a.sqlite") as store, pytest.raises(ReplayError, match="episode"):
        # episode 0 is done (not replayed); episode 1 is new: force a replay of episode 0
        store._conn.execute("UPDATE episodes SET status='running'")
        Engine(store, SerialExecutor(), plans, optimizer_factory=other).run()


class _Nudged:
    """``TinyOptimizer`` whose asks lie ``delta`` away (as on another CPU or numpy)."""

    def __init__(self, inner, delta: float) -> None:
        self.inner, self.delta = inner, delta

    def ask(self, max_requests):
        from gaitopt.optim.base import Request

        requests = self.inner.ask(max_requests)
        return [Request(r.id, r.x + np.where(r.x < 0.5, self.delta, -self.delta)) for r in requests]

    def tell(self, request_id, value):
        self.inner.tell(request_id, value)

    def recommend(self):
        return self.inner.recommend()

    def state_dict(self):
        return self.inner.state_dict()


@pytest.mark.parametrize(("delta", "resumes"), [(3e-16, True), (1e-12, True), (1e-7, False)])
def test_resume_accepts_asks_that_differ_only_in_the_last_bits(tmp_path, delta, resumes):
    """A replay off by rounding (another CPU or numpy) resumes; a changed optimiser not."""
    from gaitopt.experiments.engine import ReplayError

    plans = [RunPlan("tiny", tiny_config(), "test", NoisySphere())]
    with pytest.raises(Stop):
        _play(tmp_path / "a.sqlite", StopAfter(20), plans)
    before = _dump(tmp_path / "a.sqlite")[0]

    def nudged(config, episode):
        return _Nudged(tiny_factory(config, episode), delta)

    with open_store(tmp_path / "a.sqlite") as store:
        engine = Engine(store, SerialExecutor(), plans, optimizer_factory=nudged)
        if resumes:
            engine.run()
        else:
            with pytest.raises(ReplayError, match="another vector"):
                engine.run()
    after = _dump(tmp_path / "a.sqlite")[0]
    assert set(before) <= set(after)  # the stored trials are kept as they were
    assert len(after) == (2 * 24 + 2 * 3 * 2 if resumes else len(before))


RACE_CMA_TOML = """
description = "race-cma on the synthetic cliff"

[[configuration]]
name = "syn-race-cma"
optimizer = { method = "race-cma" }
budget_trials = 50
problem = { name = "cliff", n_dims = 4 }
protocol = { episodes = 1, top_k = 3, reevals = 2 }
"""


def test_race_cma_stopped_anywhere_resumes_to_the_uninterrupted_run(tmp_path):
    """The engine replays race-cma from the store (stops fall inside its batches)."""
    from gaitopt.experiments import config as cfg
    from gaitopt.experiments.objectives import make_objective

    (tmp_path / "race.toml").write_text(RACE_CMA_TOML)
    [config] = cfg.resolve(str(tmp_path / "race.toml")).configurations
    plans = [RunPlan("race", config, "test", make_objective(config))]

    def play(db, executor):
        with open_store(db) as store:
            Engine(store, executor, plans).run()

    play(tmp_path / "full.sqlite", SerialExecutor())
    for n in (3, 5, 9, 7):  # a generation of race-cma at N = 4 is 9 trials: stops mid-batch
        with pytest.raises(Stop):
            play(tmp_path / "part.sqlite", StopAfter(n))
    play(tmp_path / "part.sqlite", SerialExecutor())
    full = _dump(tmp_path / "full.sqlite")
    assert _dump(tmp_path / "part.sqlite") == full
    assert len([r for r in full[0] if r[1] == "search"]) == 50
