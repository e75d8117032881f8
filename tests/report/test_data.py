"""What the report reads from a real (tiny) experiment, and the figures drawn from it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gaitopt.experiments.opening import open_store
from gaitopt.params import GaitParams
from gaitopt.report import data
from gaitopt.report.labels import label_for
from tests.report.conftest import need_module


@pytest.fixture(scope="module")
def experiment(tiny_db):
    with open_store(tiny_db, create=False) as store:
        [experiment] = data.load_experiments(store)
    return experiment


def test_runs_come_in_the_files_order_with_their_data(experiment):
    assert experiment.name == "tiny"
    assert [r.configuration for r in experiment.runs] == ["pgrl-pr", "pgrl-nopr"]
    for run in experiment.runs:
        assert run.n_search == 4
        assert len(run.reevals) == 2 * 2  # K * R
        assert run.elapsed_s is not None and run.elapsed_s >= 0
        assert run.trial_seconds > 0


def test_labels_follow_the_paper():
    assert label_for("pgrl-ss-as-nopr") == "SS, AS, no PR"
    assert label_for("pgrl2") == "PGRL 2"
    assert label_for("P1+a_footpitch") == "P1 + a_FootPitch"
    assert label_for("P1-t_trans") == "P1 − T_Trans"
    assert label_for("my-own") == "my-own"


def test_running_best_is_the_best_mean_so_far():
    def point(i, x, f):
        return data.SearchPoint(i, f, False, (x,))

    # vector 0.1: 1.0 then 0.2 (mean 0.6); vector 0.2: 0.8
    points = [point(0, 0.1, 1.0), point(1, 0.2, 0.8), point(2, 0.1, 0.2)]
    assert data.running_best(points).tolist() == pytest.approx([1.0, 1.0, 0.8])


def test_running_best_matches_brute_force_on_repeated_vectors():
    rng = np.random.default_rng(5)
    xs = rng.integers(0, 4, 60)  # 4 vectors tried again and again, as sequential sampling does
    points = [
        data.SearchPoint(i, float(rng.normal()), False, (float(x),)) for i, x in enumerate(xs)
    ]
    brute = []
    for i in range(len(points)):
        seen: dict[tuple[float, ...], list[float]] = {}
        for p in points[: i + 1]:
            seen.setdefault(p.x, []).append(p.fitness)
        brute.append(max(np.mean(v) for v in seen.values()))
    assert data.running_best(points).tolist() == pytest.approx(brute)


def test_the_stored_best_gait_replays_its_stored_trial_exactly(tiny_db):
    from gaitopt.sim.trial import run_trial

    with open_store(tiny_db, create=False) as store:
        gait = data.stored_gait(store, "pgrl-pr")
        by_episode = data.stored_gait(store, "pgrl-pr", episode=0)
        with pytest.raises(data.GaitLookupError, match="no run"):
            data.stored_gait(store, "nope")
    assert by_episode == gait  # one episode: its best is the run's best
    assert gait.individual is not None and gait.samples == 2
    outcome = run_trial(GaitParams(**gait.params), gait.trial_settings(), gait.seed)
    assert outcome.fitness == gait.stored_fitness


def test_table_ii_puts_the_searched_parameters_first(experiment):
    run = experiment.runs[0]
    rows = data.parameter_table(run.identity, run.result.best.params)
    searched = [r.name for r in rows if r.searched]
    assert searched == list(run.identity["parameter_set"])
    assert len(rows) == 13
    assert all(r.low <= r.final <= r.high for r in rows)


def test_figures_are_drawn_from_the_store(experiment, tmp_path):
    need_module("matplotlib")
    from PIL import Image

    from gaitopt.report import box_figure, figures, phase

    box = box_figure.box_plot(experiment, tmp_path / "box.png")
    evo = figures.evolution_plot(experiment.runs[0], tmp_path / "evo.png")
    run = experiment.runs[0]
    params = GaitParams(**run.result.best.params)
    settings = data.trial_settings(run.identity["trial"])
    traces = phase.phase_reset_traces(params, settings, seed=1, duration_s=4.0)
    assert traces.with_reset.resets and not traces.without_reset.resets
    assert traces.without_reset.contacts
    assert np.allclose(traces.without_reset.offset_rad, 0.0, atol=1e-6)  # free-running clock
    fig1 = figures.phase_reset_plot(traces, tmp_path / "fig1.png")
    for path in (box, evo, fig1):
        pixels = np.asarray(Image.open(path).convert("L"), dtype=float)
        assert pixels.shape[0] > 200 and pixels.std() > 10  # not blank


PARAMS_TOML = """
description = "Sec. VIII-C's shape on a synthetic problem"
[defaults]
budget_trials = 12
problem = { name = "cliff", n_dims = 4 }
optimizer = { method = "pgrl", preset = "pgrl2" }
protocol = { episodes = 1, top_k = 2, reevals = 2 }
[[configuration]]
name = "P1-t_trans"
problem = { name = "cliff", n_dims = 3 }
[[configuration]]
name = "P1"
[[configuration]]
name = "P1+a_footpitch"
problem = { name = "cliff", n_dims = 5 }
"""


def test_a_parameter_experiment_reports_against_p1_without_a_robot(tmp_path, capsys):
    need_module("matplotlib")
    from gaitopt.cli import main

    config = tmp_path / "sets.toml"
    config.write_text(PARAMS_TOML)
    db = tmp_path / "sets.sqlite"
    assert main(["experiment", str(config), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    with open_store(db, create=False) as store:
        [experiment] = data.load_experiments(store)
    # the file's order, the paper's labels; a synthetic run has no gait to film
    assert [r.label for r in experiment.runs] == ["P1 − T_Trans", "P1", "P1 + a_FootPitch"]
    assert experiment.best_run() is None
    capsys.readouterr()
    assert main(["report", "--db", str(db), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    page = tmp_path / "out" / "sets.html"
    assert capsys.readouterr().out.strip() == str(page)
    text = page.read_text()
    assert "No re-evaluated individual of the simulated robot" in text
    assert text.count("<img ") == 1 + 3  # the box plot and Fig. 5 of each run


def test_episode_medians_group_the_reevaluations_by_episode(experiment):
    import dataclasses

    run = experiment.runs[0]
    assert data.episode_medians(run) == [float(np.median(run.reeval_fitness))]  # E = 1
    # K = 2: individuals 0, 1 are episode 0 and 2, 3 episode 1 (R = 2 each)
    values = [1.0, 2.0, 3.0, 10.0, 5.0, 6.0, 7.0, 8.0]
    trials = tuple(
        data.StoredTrial(individual=i // 2, repetition=i % 2, seed=i, fitness=f, params=None)
        for i, f in enumerate(values)
    )
    two = dataclasses.replace(run, reevals=trials)
    assert data.episode_medians(two) == [2.5, 6.5]
    # the reference: one gait, its repetitions cut into groups of K * R = 4
    identity = {**run.identity, "optimizer": {**run.identity["optimizer"], "method": "reference"}}
    reference = tuple(
        data.StoredTrial(individual=0, repetition=i, seed=i, fitness=f, params=None)
        for i, f in enumerate(values)
    )
    ref = dataclasses.replace(run, identity=identity, reevals=reference)
    assert data.episode_medians(ref) == [2.5, 6.5]


def test_a_run_of_a_builtin_configuration_is_described_by_this_installation(tmp_path):
    """The stored source of a built-in group is a path into the checkout it ran from,
    which may hold an older description; the report uses the installed one, as on a
    machine without that checkout. A file of the user's own keeps its own."""
    from gaitopt.experiments import config as cfg

    peers = cfg.builtin_groups()["peers"]
    old_checkout = tmp_path / "old" / "src" / "gaitopt" / "experiments" / "configs"
    old_checkout.mkdir(parents=True)
    (old_checkout / "peers.toml").write_text(
        (Path(peers.source).read_text()).replace(peers.description, "an older description")
    )
    name, description, order = data._group_of(str(old_checkout / "peers.toml"))
    assert (name, description) == ("peers", peers.description)
    assert order == [c.name for c in peers.configurations]
    absent = data._group_of("/nowhere/src/gaitopt/experiments/configs/peers.toml")
    assert absent[1] == peers.description
    own = tmp_path / "peers.toml"
    own.write_text((old_checkout / "peers.toml").read_text())
    assert data._group_of(str(own))[1] == "an older description"
