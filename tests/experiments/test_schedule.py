"""The dry run's range: the batch structure and the machine's load (issue 17)."""

from __future__ import annotations

import json
import time

import pytest

from gaitopt.cli import main
from gaitopt.experiments import schedule
from gaitopt.experiments.schedule import Chain, Machine, makespan_s, wall_range


def test_an_episode_of_single_trials_cannot_use_more_than_one_worker():
    assert makespan_s([Chain(1.0, (1,) * 5)], workers=4) == pytest.approx(5.0)


def test_batches_wait_for_their_last_trial_and_episodes_fill_the_gaps():
    # one episode: a batch of 3 on 2 workers takes 2 rounds, then a batch of 1
    assert makespan_s([Chain(1.0, (3, 1))], workers=2) == pytest.approx(3.0)
    # two such episodes side by side fill each other's idle workers: 8 trials, 2 workers
    assert makespan_s([Chain(1.0, (3, 1))] * 2, workers=2) == pytest.approx(4.0)
    # independent trials: the ideal
    assert makespan_s([Chain(0.5, (8,))], workers=4) == pytest.approx(1.0)


def test_the_range_widens_with_the_load_and_with_workers_side_by_side():
    chains = [Chain(1.0, (10,))]
    quiet = wall_range(chains, Machine(cores=2, workers=1, load=0.0))
    assert quiet.quiet_s == pytest.approx(10.0)
    assert quiet.loaded_s == pytest.approx(10.0 + schedule.START_S)  # a core of its own
    loaded = wall_range(chains, Machine(cores=2, workers=1, load=3.0))  # half a core
    assert loaded.quiet_s == quiet.quiet_s
    assert loaded.loaded_s == pytest.approx(2 * 10.0 + 2 * schedule.START_S)
    two = wall_range(chains, Machine(cores=2, workers=2, load=0.0))
    assert two.quiet_s == pytest.approx(5.0)
    assert two.loaded_s == pytest.approx(5.0 / schedule.CPU_EFFICIENCY_SIDE_BY_SIDE + 2.0)


SHORT_TOML = """
description = "hand-tuned gait, short trials"

[[configuration]]
name = "short-reference"
optimizer = { method = "reference" }
parameters = { set = "P1" }
start = "hand-tuned"
trial = { d_exp_m = 0.5 }
protocol = { episodes = 1, top_k = 2, reevals = 3 }
"""


def test_the_dry_run_range_contains_the_measured_time_of_a_small_run(tmp_path, capsys, monkeypatch):
    """Six trials of the hand-tuned gait (the calibrated gait itself), in this process.

    Robust to the machine's load, which changes between a dry run and a run on a
    shared machine: the run is measured first, its own CPU time over its wall time is
    the share of a core it got, and the dry run is then asked at the load that gives
    that share (its load average replaced by that one, everything else its own). So
    the check is the dry run's model (calibrated CPU seconds per trial, start-up, the
    load's effect), not the load's luck. The low end: trials of other seeds walk the
    0.5 m in slightly other times, so the run may be a little under it; 20 % allowed.
    """
    toml = tmp_path / "short.toml"
    toml.write_text(SHORT_TOML)
    run = ["experiment", str(toml), "--db", str(tmp_path / "run.sqlite"), "--workers", "1"]
    wall0, cpu0 = time.perf_counter(), time.process_time()
    assert main([*run, "--quiet"]) == 0
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    share = min(1.0, cpu / wall)
    cores = 2
    load = cores / share - 1  # Machine.share for one worker: cores / (load + 1)
    monkeypatch.setattr(schedule.os, "cpu_count", lambda: cores)
    monkeypatch.setattr(schedule.os, "getloadavg", lambda: (load, load, load))
    capsys.readouterr()
    dry = ["experiment", str(toml), "--db", str(tmp_path / "dry.sqlite"), "--workers", "1"]
    assert main([*dry, "--dry-run", "--json"]) == 0
    estimate = json.loads(capsys.readouterr().out)
    low, high = estimate["wall_s"]["low"], estimate["wall_s"]["high"]
    assert estimate["runs"][0]["trials"] == 6
    assert estimate["assumed"]["core_share"] == pytest.approx(share)
    assert 0.8 * low <= wall <= high, (low, wall, high, cpu)
