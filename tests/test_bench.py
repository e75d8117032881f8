"""``gaitopt bench`` and its measurements: they run and they measure the right thing.

No timings are asserted (the machine may be loaded); only that the figures exist,
that the replay is the trial's physics and that worker counts agree on results.
"""

from __future__ import annotations

import json

import numpy as np

from gaitopt import bench
from gaitopt.cli import main
from gaitopt.definition.world import World
from gaitopt.sim.trial import TrialDefinition, shared_robot


def test_the_replay_is_the_trial_physics_bit_for_bit():
    pushes = World(push_rate_hz=5.0)
    settings = TrialDefinition(d_exp_m=100.0, time_limit_s=1.5, world=pushes)
    records = bench.record_trial(settings, seed=4)
    trial_qpos = shared_robot().data.qpos.copy()
    assert any(push.any() for _, push in records)  # the pushes are replayed too
    wall, replay_qpos = bench.replay(records, settings, seed=4)
    assert wall > 0
    assert np.array_equal(trial_qpos, replay_qpos)


def test_parallel_batches_agree_across_worker_counts():
    result = bench.parallel(2, 2, d_exp_m=0.3)
    rows = result["by_workers"]
    assert [r["workers"] for r in rows] == [1, 2]
    assert rows[0]["efficiency"] == 1.0
    assert 0 < result["peak_rss_mb"] < 10_000
    assert rows[0]["sim_s"] == rows[1]["sim_s"]
    assert rows[0]["schedule_bound_efficiency"] == 1.0
    assert 0.5 <= rows[1]["schedule_bound_efficiency"] <= 1.0  # 2 trials on 2 workers


def test_machine_ceiling_runs_every_process_count():
    result = bench.machine_ceiling(2, sim_seconds=0.5)
    rows = result["by_workers"]
    assert [r["workers"] for r in rows] == [1, 2]
    assert rows[0]["efficiency"] == 1.0
    # the efficiency is the per-process rate over the one-process rate (no bound on it
    # is asserted: on a loaded machine the one-process run may be the slower one)
    assert rows[1]["sim_s_per_wall_s"] > 0
    expected = rows[1]["sim_s_per_wall_s"] / rows[0]["sim_s_per_wall_s"]
    # both rates are rounded to 0.1 and the efficiency to 0.001
    tolerance = 0.05 * (1.0 + expected) / rows[0]["sim_s_per_wall_s"] + 0.0005 + 1e-9
    assert abs(rows[1]["efficiency"] - expected) <= tolerance


def test_bench_quick_prints_every_headline_figure(capsys):
    assert main(["bench", "--quick", "--json", "--workers", "1", "--episode-trials", "2"]) == 0
    result = json.loads(capsys.readouterr().out)
    for key in (
        "physics_steps_per_s",
        "trial_steps_per_s",
        "ratio",
        "parallel_efficiency",
        "machine_parallel_efficiency",
        "peak_rss_mb",
        "episode_wall_s",
        "trial_cpu_s_per_sim_s",
        "default_trial_cpu_s",
    ):
        assert key in result, key
    from gaitopt.robots import jupp

    assert result["timestep_s"] == jupp.physics_timestep_s()  # the default model is measured
    assert result["default_trial_cpu_s"] > 0 and result["trial_cpu_s_per_sim_s"] > 0
    assert result["episode"]["trials"] == 2
    assert set(result["episode"]["schedule_bound_efficiency"]) == {"2", "4", "8"}
    assert result["d_exp_growth"]["trials"]
    assert result["machine"]["cpus"] >= 1


def test_bench_rejects_bad_sizes(capsys):
    assert main(["bench", "--episode-trials", "-1"]) == 2
    assert "episode-trials" in capsys.readouterr().err


def test_makespan_waits_for_each_batch():
    # two batches: [3, 1] then [2]; on 2 workers: max(3, 1) + 2
    assert bench.makespan([3.0, 1.0, 2.0], [2, 1], 2) == 5.0
    assert bench.makespan([3.0, 1.0, 2.0], [2, 1], 1) == 6.0
    # one batch of three on two workers: greedy puts the third on the first free one
    assert bench.makespan([1.0, 1.0, 1.0], [3], 2) == 2.0


def test_episode_batches_cover_the_budget():
    from gaitopt.experiments import config as cfg

    [reference] = cfg.resolve("pgrl2").configurations
    config = reference.with_overrides(budget_trials=50, episodes=1)
    sizes = bench.episode_batches(config, [1.0 + 0.01 * k for k in range(50)])
    assert sum(sizes) == 50 and min(sizes) >= 1


def test_solver_iterations_are_counted_per_physics_step():
    from gaitopt.sim.trial import shared_robot

    iterations = bench.solver_iterations_per_step(1.0)
    assert 1.0 <= iterations <= shared_robot().model.opt.iterations
    assert "counting" not in repr(shared_robot().step)  # the robot's own step is back


def test_step_stats_see_the_walking_solver_work_harder_than_the_standing_one():
    standing = bench.step_stats(1.0, walking=False)
    walking = bench.step_stats(1.0)
    assert standing["friction_rows"] == walking["friction_rows"] == 19  # one per servo
    assert standing["contacts"] > walking["contacts"]  # two flat soles against one-ish
    assert standing["iterations"] < walking["iterations"]
