"""The operator session on the store: requests, records, discards, refusals, ranges."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitopt.experiments import config as cfg
from gaitopt.experiments.engine import registry_optimizer
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.store import StoreError
from gaitopt.lab import journal
from gaitopt.lab.measurement import Measurement, RecordError
from gaitopt.lab.request import make_request, write_json
from gaitopt.lab.session import (
    LabSettings,
    Session,
    SessionError,
    configuration_from_identity,
)
from gaitopt.params import PARAMETERS

REAL = cfg.resolve("real").configurations[0]


def small(config: cfg.Configuration = REAL, budget: int = 4) -> cfg.Configuration:
    config = config.with_overrides(budget_trials=budget)
    return dataclasses.replace(config, trial=dataclasses.replace(config.trial, d_exp_m=0.5))


@pytest.fixture
def store(tmp_path):
    with open_store(tmp_path / "lab.sqlite") as s:
        yield s


@pytest.fixture
def session(store):
    return Session.start(store, "jupp", small())[0]


def test_real_configuration_is_the_papers():
    assert REAL.optimizer.method == "pgrl" and REAL.optimizer.preset == "pgrl2"
    assert REAL.trial.d_exp_m == 3.0 and REAL.start == "hand-tuned"
    assert REAL.parameter_set == tuple(p.name for p in PARAMETERS if p.real_robot)


def test_first_request_is_the_hand_tuned_gait(session):
    request = session.next()
    assert request.trial == 1 and request.attempt == 1
    start = session.base
    for name in REAL.parameter_set:
        assert getattr(request.params, name) == pytest.approx(getattr(start, name))


def test_next_again_repeats_the_request_and_issues_nothing_new(session, store):
    first = session.next()
    again = session.next()
    assert again == first
    assert journal.last_issued_index(store, "jupp") == 0
    assert store.connection.execute("SELECT COUNT(*) FROM lab_issued").fetchone()[0] == 1


def test_record_needs_an_issued_request_and_takes_it_once(session, store):
    with pytest.raises(SessionError, match="no trial is pending"):
        session.record(Measurement(0.4, 5.0, fell=True))
    session.next()
    with pytest.raises(SessionError, match="trial 2 is not pending"):
        session.record(Measurement(0.4, 5.0), trial=2)
    record = session.record(Measurement(0.4, 5.0, fell=True), trial=1)
    assert record.trial_index == 0 and record.outcome["reason"] == "fell"
    with pytest.raises(SessionError, match="trial 1 is already recorded"):
        session.record(Measurement(0.4, 5.0))
    with pytest.raises(SessionError, match="trial 1 is already recorded"):
        session.record(Measurement(0.4, 5.0), trial=1)
    assert len(store.search_trials("jupp", 0)) == 1


@pytest.mark.parametrize(
    ("measurement", "message"),
    [
        (Measurement(-0.1, 5.0), "cannot be negative"),
        (Measurement(0.3, 0.0), "must be positive"),
        (Measurement(0.3, float("nan")), "finite"),
        (Measurement(float("inf"), 3.0), "finite"),
        (Measurement(0.5, 0.5), "faster than v_max"),
        (Measurement(0.5, 5.0, fell=True), "cannot have fallen"),
        (Measurement(0.6, 5.0), "beyond this run's d_exp"),
    ],
)
def test_impossible_values_are_refused_and_nothing_stored(session, store, measurement, message):
    session.next()
    with pytest.raises(RecordError, match=message):
        session.record(measurement)
    assert store.search_trials("jupp", 0) == {}


def test_discard_logs_and_asks_the_same_trial_again(session, store):
    first = session.next()
    assert session.discard("left the tracker's area") == 1
    again = session.next()
    assert (again.trial, again.attempt, again.params) == (first.trial, 2, first.params)
    record = session.record(Measurement(0.5, 5.0))
    assert record.outcome["attempt"] == 2
    [d] = journal.discards(store, "jupp")
    assert (d.trial_index, d.attempt, d.why) == (0, 1, "left the tracker's area")
    assert session.progress().discarded == 1 and session.progress().recorded == 1
    with pytest.raises(SessionError, match="say why"):
        session.discard("  ")


def test_a_finished_run_issues_nothing_and_stores_its_best(session, store):
    values = [(0.5, 5.0), (0.3, 4.0), (0.5, 4.5), (0.2, 3.0)]
    for distance, time in values:
        session.next()
        session.record(Measurement(distance, time))
    assert session.next() is None
    assert store.episode_status("jupp") == {0: "done"}
    assert store.episode_best("jupp", 0) is not None
    assert store.individuals("jupp")
    progress = session.progress()
    assert progress.finished and progress.best.trial == 3
    with pytest.raises(SessionError, match="finished"):
        session.record(Measurement(0.5, 5.0))


def test_start_again_with_the_same_settings_continues_and_other_settings_are_refused(store):
    session, created = Session.start(store, "jupp", small())
    session.next()
    session.record(Measurement(0.5, 5.0))
    again, created_again = Session.start(store, "jupp", small())
    assert created and not created_again
    assert again.progress().recorded == 1
    with pytest.raises(SessionError, match="other settings .changed: budget_trials"):
        Session.start(store, "jupp", small(budget=5))
    with pytest.raises(SessionError, match="lab.heading_deg"):
        Session.start(store, "jupp", small(), LabSettings(heading_deg=90.0))


def test_lab_and_simulation_runs_do_not_mix(store, tmp_path):
    config = small()
    store.register_run("sim", config.name, "x", config.identity(), config.identity_hash(), 1)
    with pytest.raises(SessionError, match="not a robot run"):
        Session.start(store, "sim", config)
    with pytest.raises(SessionError, match="not a robot run"):
        Session.open(store, "sim")
    before = [(r.name, r.search_trials) for r in store.runs()]
    with pytest.raises(SessionError, match="holds 1 simulated run of gaitopt experiment or "):
        Session.start(store, "jupp", config)  # a robot run goes in a database of its own
    assert [(r.name, r.search_trials) for r in store.runs()] == before
    assert not journal.has_tables(store)
    with open_store(tmp_path / "robot.sqlite") as robot:
        Session.start(robot, "jupp", config)
        with pytest.raises(StoreError, match="changed: lab"):  # what gaitopt experiment would do
            robot.register_run(
                "jupp", config.name, "x", config.identity(), config.identity_hash(), 1
            )


def test_bad_names_and_unknown_runs(store):
    with pytest.raises(SessionError, match="run name"):
        Session.start(store, "../etc", small())
    with pytest.raises(SessionError, match="no run 'ghost'"):
        Session.open(store, "ghost")


@pytest.mark.parametrize(
    "config", [c for g in cfg.builtin_groups().values() for c in g.configurations if not c.problem]
)
def test_the_stored_identity_rebuilds_the_configuration(config):
    config = dataclasses.replace(config, protocol=dataclasses.replace(config.protocol, episodes=1))
    identity = {**config.identity(), "lab": {"heading_deg": 0.0}}
    assert configuration_from_identity(identity) == dataclasses.replace(config, description="")


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=9, max_size=9))
def test_parameters_sent_never_leave_their_ranges(x):
    session = Session(None, "jupp", small(), LabSettings())  # gait() needs no store
    params = session.gait(np.array(x))
    for p in PARAMETERS:
        assert p.low <= getattr(params, p.name) <= p.high


def test_a_request_file_sends_values_without_float_noise(session, tmp_path):
    """0.3, not 0.30000000000000004: what the linear map gives back, rounded to 12
    significant digits; the store keeps what the file sends, the vector stays exact."""
    x = session.pset.to_unit(session.base)  # the hand-tuned gait, through the map and back
    assert session.pset.to_physical(x, session.base).phi_reset != -0.2  # the noise
    assert session.gait(x).as_dict() == session.base.as_dict()
    request = session.next()
    path = write_json(request, tmp_path / "r.json")
    sent = json.loads(path.read_text())["params"]
    assert all(float(f"{v:.12g}") == v for v in sent.values()), sent
    record = session.record(Measurement(0.2, 4.0))
    assert record.params == sent and record.x == request.x


def test_a_request_outside_the_ranges_cannot_be_built(session):
    good = session.next()
    bad = good.params.replace(a_swing=0.3)
    with pytest.raises(ValueError, match="a_swing"):
        make_request(**{**dataclasses.asdict(good), "params": bad})


def test_a_preset_whose_values_changed_in_the_code_is_refused(store):
    Session.start(store, "jupp", small())
    (text,) = store.connection.execute("SELECT identity FROM runs WHERE name='jupp'").fetchone()
    identity = json.loads(text)
    identity["resolved_optimizer_settings"]["eta_max"] = 0.9  # as if the code said 0.9 then
    with store.transaction():
        store.connection.execute(
            "UPDATE runs SET identity=? WHERE name='jupp'", (json.dumps(identity),)
        )
    with pytest.raises(SessionError, match="preset 'pgrl2' has other values .*settings.eta_max"):
        Session.open(store, "jupp")


def test_the_file_is_the_whole_state_copy_it_mid_run_and_carry_on(tmp_path):
    """Half a run on one machine, the file copied, the rest on another: one run."""
    results = [(0.5, 5.0), (0.2, 4.0), (0.5, 4.5), (0.4, 3.0), (0.5, 6.0)]

    def play(session: Session, values) -> None:
        for distance, time_s in values:
            session.next()
            session.record(Measurement(distance, time_s))

    with open_store(tmp_path / "one.sqlite") as store:
        play(Session.start(store, "jupp", small(budget=5))[0], results)
        whole = [(r.x, r.fitness) for r in store.search_trials("jupp", 0).values()]
    first = tmp_path / "first" / "lab.sqlite"
    with open_store(first) as store:
        session = Session.start(store, "jupp", small(budget=5))[0]
        play(session, results[:2])
        session.next()  # issued, then the machine is switched off
    other = tmp_path / "other" / "lab.sqlite"
    other.parent.mkdir()
    other.write_bytes(first.read_bytes())  # closed: the WAL is checkpointed into the file
    with open_store(other, create=False) as store:
        session = Session.open(store, "jupp")
        assert session.next().trial == 3
        play(session, results[2:])
        assert [(r.x, r.fitness) for r in store.search_trials("jupp", 0).values()] == whole


RACE_CMA_TOML = """
description = "the real-robot setting with gaitopt's own optimiser"

[[configuration]]
name = "real-race-cma"
description = "starred parameters, d_exp = 3 m, race-cma from the hand-tuned gait"
optimizer = { method = "race-cma" }
budget_trials = 1000
parameters = { set = "real" }
start = "hand-tuned"
trial = { d_exp_m = 3.0, gyro_feedback = true, phase_reset = true, disturbances = true }
protocol = { episodes = 1, top_k = 10, reevals = 10 }
"""


def test_race_cma_in_robot_mode_survives_a_crash_in_the_middle_of_a_batch(tmp_path):
    """A configuration names ``optimizer = { method = "race-cma" }``; the machine dies
    with a trial of a batch issued and others of the same batch recorded; the copied
    file carries on to the same run as one without a crash."""
    (tmp_path / "race.toml").write_text(RACE_CMA_TOML)
    config = small(cfg.resolve(str(tmp_path / "race.toml")).configurations[0], budget=30)
    assert config.optimizer.method == "race-cma"
    rng = np.random.default_rng(4)
    # walks of 0.5 m (d_exp here) in 2.5 to 6 s, and falls after 0.1 to 0.4 m
    results = [
        (0.5, float(rng.uniform(2.5, 6.0)), False)
        if rng.random() < 0.7
        else (float(rng.uniform(0.1, 0.4)), float(rng.uniform(2.0, 5.0)), True)
        for _ in range(30)
    ]

    def play(session: Session, values) -> None:
        for distance, time_s, fell in values:
            session.next()
            session.record(Measurement(distance, time_s, fell=fell))

    with open_store(tmp_path / "one.sqlite") as store:
        session = Session.start(store, "jupp", config)[0]
        play(session, results)
        whole = [(r.x, r.fitness) for r in store.search_trials("jupp", 0).values()]
        assert session.next() is None and session.progress().finished
    batch = len(registry_optimizer(config, 0).ask(1000))  # the first generation's size
    assert 5 < batch < 30  # the crash below falls inside the first batch, the run past it
    crash_at = batch // 2
    first = tmp_path / "first" / "lab.sqlite"
    first.parent.mkdir()
    with open_store(first) as store:
        session = Session.start(store, "jupp", config)[0]
        play(session, results[:crash_at])
        issued = session.next()  # issued, then the machine is switched off
    other = tmp_path / "other" / "lab.sqlite"
    other.parent.mkdir()
    other.write_bytes(first.read_bytes())
    with open_store(other, create=False) as store:
        session = Session.open(store, "jupp")
        again = session.next()
        assert again.trial == crash_at + 1 and again.params == issued.params
        play(session, results[crash_at:])  # next() again hands out the issued trial
        assert [(r.x, r.fitness) for r in store.search_trials("jupp", 0).values()] == whole
        best = store.episode_best("jupp", 0)
    assert best is not None


def test_progress_counts_the_recorded_trials_of_a_batch_not_yet_complete(tmp_path):
    """race-cma's first batch is the hand-tuned gait and 10 candidates: after its first
    trial, the status already recommends that gait with that trial's fitness; and the
    trials still asked are those of the same batch, unchanged by the look."""
    (tmp_path / "race.toml").write_text(RACE_CMA_TOML)
    config = small(cfg.resolve(str(tmp_path / "race.toml")).configurations[0], budget=30)
    with open_store(tmp_path / "lab.sqlite") as store:
        session = Session.start(store, "jupp", config)[0]
        assert session.progress().policy_samples == 0
        first = session.next()
        session.record(Measurement(0.5, 4.0, fell=False))
        progress = session.progress()
        [stored] = store.search_trials("jupp", 0).values()
        assert progress.policy_samples == 1
        assert progress.policy_mean_fitness == pytest.approx(stored.fitness)
        assert progress.policy_params == first.params.as_dict()  # the start gait
        again = [session.next().params for _ in range(2)]  # looking twice changes nothing
        assert again[0] == again[1] and again[0] != first.params
