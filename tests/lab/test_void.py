"""Voiding a recorded trial: logged, re-issued, and the optimiser rebuilt without it.

The check that matters: a run where a typing error was recorded and then voided
and re-recorded ends with exactly the trials of a run where the right value was
recorded in the first place (vectors, seeds, fitness, and the next request).
"""

from __future__ import annotations

import dataclasses

import pytest

from gaitopt.experiments import config as cfg
from gaitopt.experiments.opening import open_store
from gaitopt.lab import journal
from gaitopt.lab.measurement import Measurement
from gaitopt.lab.session import Session, SessionError

from .helpers import dump

BUDGET = 12


def config() -> cfg.Configuration:
    real = cfg.resolve("real").configurations[0].with_overrides(budget_trials=BUDGET)
    return dataclasses.replace(real, trial=dataclasses.replace(real.trial, d_exp_m=0.5))


def measured(trial: int) -> Measurement:
    """What the robot 'walked' in trial ``trial`` (a fixed, varied function of it)."""
    return Measurement(0.05 + 0.4 * ((trial * 0.379) % 1.0), 5.0)


TYPO = Measurement(0.04, 50.0)  # 0.4 m in 5 s typed as 0.04 m in 50 s


def record(session: Session, trials: int, typo_at: int | None = None) -> None:
    for _ in range(trials):
        request = session.next()
        assert request is not None
        m = TYPO if request.trial == typo_at else measured(request.trial)
        session.record(m, trial=request.trial)


def state(session: Session) -> tuple:
    trials = session.store.search_trials(session.run, 0)
    pending = session.pending()
    return (
        [(i, r.x, r.seed, r.fitness) for i, r in sorted(trials.items())],
        None if pending is None else (pending.trial, pending.x, pending.seed),
    )


@pytest.fixture
def sessions(tmp_path):
    with open_store(tmp_path / "typo.sqlite") as a, open_store(tmp_path / "right.sqlite") as b:
        yield Session.start(a, "jupp", config())[0], Session.start(b, "jupp", config())[0]


def test_a_trial_voided_inside_its_batch_is_issued_again_and_the_run_is_as_if_typed_right(
    sessions,
):
    typo, right = sessions
    first_batch = typo._replay().batches[0]
    assert len(first_batch) >= 2, "the test needs a batch of two trials or more"
    wrong = first_batch.start + 1  # the batch's first trial (1-based) was mistyped
    record(typo, first_batch.stop - 1, typo_at=wrong)  # the batch's last trial still open
    original = typo.store.search_trials("jupp", 0)[wrong - 1]

    assert typo.void(wrong, "typed 0.04 m for 0.4 m") == [wrong]

    request = typo.next()
    assert request.trial == wrong and request.attempt == 2
    assert request.x == original.x and request.seed == original.seed
    [void] = journal.voids(typo.store, "jupp")
    assert void.why == "typed 0.04 m for 0.4 m" and void.trial["fitness"] == original.fitness
    typo.record(measured(wrong), trial=wrong)
    record(typo, BUDGET - (first_batch.stop - 1))
    record(right, BUDGET)
    assert state(typo) == state(right)
    assert typo.progress().voided == 1 and right.progress().voided == 0


def test_a_trial_of_an_earlier_batch_is_voided_only_with_the_trials_that_depend_on_it(
    sessions,
):
    typo, right = sessions
    first_batch = typo._replay().batches[0]
    wrong = first_batch.start + 1
    done = first_batch.stop + 2  # two trials into the second batch
    record(typo, done, typo_at=wrong)
    before = dump(typo.store.path)

    with pytest.raises(SessionError, match=rf"trials {first_batch.stop + 1}\.\.{done} were"):
        typo.void(wrong, "typo")
    assert dump(typo.store.path) == before  # refused: nothing written

    voided = typo.void(wrong, "typo", and_later=True)
    assert voided == [wrong, *range(first_batch.stop + 1, done + 1)]
    assert typo.pending().trial == wrong
    reasons = {v.trial_index + 1: v.why for v in journal.voids(typo.store, "jupp")}
    assert reasons[wrong] == "typo" and reasons[done] == f"chosen after voided trial {wrong} (typo)"

    record(typo, BUDGET - first_batch.stop + 1)
    record(right, BUDGET)
    assert state(typo) == state(right)


def test_voiding_in_a_finished_run_opens_it_again_and_it_finishes_again(sessions):
    typo, right = sessions
    record(typo, BUDGET, typo_at=BUDGET)
    assert typo.next() is None and typo.store.episode_status("jupp") == {0: "done"}

    typo.void(BUDGET, "typo")
    assert typo.store.episode_status("jupp") == {0: "running"}
    assert typo.store.individuals("jupp") == []
    record(typo, 1)
    record(right, BUDGET)
    assert typo.next() is None and typo.store.episode_status("jupp") == {0: "done"}
    assert state(typo) == state(right)
    assert typo.store.individuals("jupp") == right.store.individuals("jupp")
    assert typo.store.episode_best("jupp", 0) == right.store.episode_best("jupp", 0)


def test_only_recorded_trials_are_voided_and_with_a_reason(sessions):
    typo, _ = sessions
    record(typo, 1)
    typo.next()  # trial 2 issued, not recorded: discard it instead
    with pytest.raises(SessionError, match="trial 2 is not recorded"):
        typo.void(2, "typo")
    with pytest.raises(SessionError, match="say why"):
        typo.void(1, "  ")
