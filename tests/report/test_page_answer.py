"""What an experiment's page says first and draws: the answer, the box plot's layout,
and which pooled p values are bold, on experiments built from the tiny store."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitopt.experiments.protocol import summarize
from gaitopt.experiments.results import RunResult
from gaitopt.report import data, stats
from gaitopt.report.box_figure import DOTS_BELOW_N, box_layout
from gaitopt.report.figures import episode_colour
from gaitopt.report.page_answer import answer, answer_html
from gaitopt.report.page_results import box_section


def crafted(base, configuration, episode_values, *, top_k=2, trial=None):
    """``base`` with one episode per entry of ``episode_values``, whose re-evaluations
    (shape (K * R,) each, R = size / K) are those values."""
    episodes = len(episode_values)
    reevals = len(episode_values[0]) // top_k
    trials = [
        data.StoredTrial(e * top_k + i // reevals, i % reevals, 1000 * e + i, float(f), None, 0.1)
        for e, values in enumerate(episode_values)
        for i, f in enumerate(values)
    ]
    identity = {
        **base.identity,
        "name": configuration,
        "protocol": {"episodes": episodes, "top_k": top_k, "reevals": reevals},
        "trial": {**base.identity.get("trial", {}), **(trial or {})},
    }
    fitness = [t.fitness for t in trials]
    result = RunResult(configuration, summarize(fitness), base.result.best, max(fitness), reevals)
    return dataclasses.replace(
        base,
        name=configuration,
        configuration=configuration,
        label=configuration,
        identity=identity,
        episodes_planned=episodes,
        episodes_done=episodes,
        reevals=tuple(trials),
        result=result,
    )


def experiment_of(*runs):
    return data.Experiment("built", "", "built.toml", tuple(runs))


def around(rng, centres, size=4):
    return [rng.normal(c, 0.01, size) for c in centres]


def test_the_answer_names_the_leader_and_the_episode_level_p(base_run):
    rng = np.random.default_rng(1)
    fast = crafted(base_run, "fast", around(rng, np.linspace(1.40, 1.45, 10)))
    slow = crafted(base_run, "slow", around(rng, np.linspace(1.30, 1.35, 10)))
    found = answer(experiment_of(slow, fast))
    assert found is not None and (found.leader, found.runner_up) == ("fast", "slow")
    expected = stats.mann_whitney_u(
        data.episode_medians(fast), data.episode_medians(slow), exact=True
    )
    assert found.episode_test is not None
    assert found.episode_test.p_holm == pytest.approx(expected.p_value)  # one pair: Holm = p
    assert found.episode_test.n_a == found.episode_test.n_b == 10
    text = answer_html(found)
    assert text.startswith('<p class="answer"><b>fast</b> leads')
    assert f"U test p = {stats.format_p(expected.p_value)}" in text
    assert "the lead is a finding" in text and "(10 episodes each, one value per episode)" in text


def test_the_answer_says_plainly_when_two_episodes_cannot_reach_005(base_run):
    rng = np.random.default_rng(2)
    fast = crafted(base_run, "fast", around(rng, [1.40, 1.41], size=20))
    slow = crafted(base_run, "slow", around(rng, [1.30, 1.31], size=20))
    found = answer(experiment_of(fast, slow))
    assert found is not None and found.smallest_p == pytest.approx(2 / 6)  # 2 / C(4, 2)
    text = answer_html(found)
    assert "not separable" in text and "too few episodes to tell" in text
    assert "cannot give a p below 0.33" in text
    assert "finding" not in text.replace("not a finding", "")


def test_the_answer_with_one_episode_each_is_not_testable(base_run):
    rng = np.random.default_rng(3)
    fast = crafted(base_run, "fast", around(rng, [1.40]))
    slow = crafted(base_run, "slow", around(rng, [1.30]))
    text = answer_html(answer(experiment_of(fast, slow)))
    assert "not testable yet" in text
    assert "There is 1 episode of fast and 1 of slow" in text
    assert "smallest p it can give is 0.33" in text


def test_no_answer_before_any_reevaluation(base_run):
    empty = dataclasses.replace(base_run, reevals=())
    assert answer(experiment_of(empty)) is None and answer_html(None) == ""


def test_ten_episodes_get_ten_distinct_colours():
    colours = [episode_colour(e) for e in range(10)]
    assert len(set(colours)) == 10
    rgb = np.array([[int(c[i : i + 2], 16) for i in (1, 3, 5)] for c in colours], dtype=float)
    gaps = np.linalg.norm(rgb[:, None] - rgb[None, :], axis=-1)[np.triu_indices(10, 1)]
    assert gaps.min() > 40  # no two alike (episodes 8 to 10 used to repeat 1 to 3)


def test_the_dots_are_coloured_by_episode_and_keyed_below_200(base_run):
    rng = np.random.default_rng(4)
    run = crafted(base_run, "pgrl", around(rng, np.linspace(1.3, 1.4, 10)))
    layout = box_layout(experiment_of(run))
    [box] = layout.boxes
    assert box.dots and box.n == 40 < DOTS_BELOW_N
    assert box.episodes.tolist() == [e for e in range(10) for _ in range(4)]
    assert layout.episode_key == tuple(range(10))
    assert layout.legend == ()  # one box colour: no one-entry legend


def test_no_dots_at_200_values_or_more(base_run):
    rng = np.random.default_rng(5)
    many = crafted(base_run, "many", around(rng, np.linspace(1.3, 1.4, 10), size=20))
    few = crafted(base_run, "few", around(rng, np.linspace(1.3, 1.4, 10), size=4))
    layout = box_layout(experiment_of(many, few))
    assert [b.n for b in layout.boxes] == [200, 40]
    assert [b.dots for b in layout.boxes] == [False, True]
    page = box_section(experiment_of(many, few), "")
    assert "at 200 or more (here 1 box) none" in page


def test_falls_are_counted_beside_the_box_not_drawn_in_it(base_run):
    rng = np.random.default_rng(6)
    values = around(rng, np.linspace(1.32, 1.44, 10))
    values[0][:2] = [0.05, 0.2]  # two falls in episode 1
    values[3][0] = 0.6  # and one in episode 4
    run = crafted(base_run, "pgrl", values)
    clean = crafted(base_run, "pgrl2", around(rng, np.linspace(1.32, 1.44, 10)))
    layout = box_layout(experiment_of(run, clean))
    assert layout.split
    box, other = layout.boxes
    assert (box.n, box.short, box.values.size) == (40, 3, 37)
    assert box.values.min() >= 1.0 and box.episodes.size == 37
    assert (other.short, other.values.size) == (0, 40)
    # the y axis spans the walks: 1.3 to 1.45, not 0.05 to 1.45
    assert box.values.max() - box.values.min() < 0.2
    page = box_section(experiment_of(run, clean), "")
    assert "counted in red below each box" in page


def test_no_split_where_every_value_reaches_d_exp(base_run):
    rng = np.random.default_rng(7)
    run = crafted(base_run, "pgrl", around(rng, np.linspace(1.3, 1.4, 10)))
    layout = box_layout(experiment_of(run))
    assert not layout.split and layout.boxes[0].short == 0


def test_a_pooled_p_the_episodes_do_not_confirm_is_not_bold(base_run):
    rng = np.random.default_rng(8)
    # 2 episodes of 40 re-evaluations each: pooled p tiny, episode-level p >= 1/3
    fast = crafted(base_run, "fast", around(rng, [1.40, 1.41], size=40))
    slow = crafted(base_run, "slow", around(rng, [1.30, 1.31], size=40))
    page = box_section(experiment_of(fast, slow), "")
    pooled = page.split("<h3>Episodes as the unit</h3>")[0]
    assert (
        stats.pairwise({"fast": fast.reeval_fitness, "slow": slow.reeval_fitness})[0].p_holm < 1e-6
    )
    assert 'class="sig"' not in page
    assert "1 below 0.05 that the episode-level test does not confirm are plain" in pooled


def test_a_pooled_p_the_episodes_confirm_stays_bold(base_run):
    rng = np.random.default_rng(9)
    fast = crafted(base_run, "fast", around(rng, np.linspace(1.40, 1.45, 10)))
    slow = crafted(base_run, "slow", around(rng, np.linspace(1.30, 1.35, 10)))
    pooled = box_section(experiment_of(fast, slow), "").split("<h3>Episodes as the unit")[0]
    assert pooled.count('class="sig"') == 1


def test_the_box_plot_draws_with_falls_and_many_values(base_run, tmp_path):
    from tests.report.conftest import need_module

    need_module("matplotlib")
    from PIL import Image

    from gaitopt.report.box_figure import box_plot

    rng = np.random.default_rng(10)
    values = around(rng, np.linspace(1.32, 1.44, 10), size=20)
    values[2][:5] = 0.1
    runs = (
        crafted(base_run, "many", values),
        crafted(base_run, "few", around(rng, np.linspace(1.3, 1.4, 10))),
    )
    path = box_plot(experiment_of(*runs), tmp_path / "box.png")
    pixels = np.asarray(Image.open(path).convert("L"), dtype=float)
    assert pixels.shape[0] > 200 and pixels.std() > 10


def test_every_shipped_configuration_is_labelled_by_its_method_not_its_run_id():
    from gaitopt.experiments import config as cfg
    from gaitopt.report.labels import label_for

    own_name = {"race-cma", "hand-tuned", "P1"}  # the paper's name is the configuration's
    for group in cfg.builtin_groups().values():
        labels = [label_for(c.name) for c in group.configurations]
        assert len(set(labels)) == len(labels), group.name  # one file: distinct labels
        for c, label in zip(group.configurations, labels, strict=True):
            assert label != c.name or c.name in own_name, (group.name, c.name)
    assert label_for("cmaes") == "CMA-ES"
    assert label_for("confirm-pso1-200") == "PSO 1, 200 trials"


def test_the_hand_tuned_row_counts_its_episodes_as_the_episode_test_does(base_run):
    from gaitopt.report.page_results import episodes_text, runs_section

    identity = {
        **base_run.identity,
        "name": "hand-tuned",
        "optimizer": {"method": "reference"},
        "protocol": {"episodes": 10, "top_k": 2, "reevals": 2},
    }
    trials = tuple(data.StoredTrial(0, i, i, 1.3 + 0.001 * i, None, 0.1) for i in range(10 * 2 * 2))
    # stored as one episode of E x K x R repetitions
    ref = dataclasses.replace(
        base_run,
        name="hand-tuned",
        configuration="hand-tuned",
        label="hand-tuned",
        identity=identity,
        episodes_planned=10,
        episodes_done=1,
        reevals=trials,
    )
    assert len(data.episode_medians(ref)) == 10
    assert episodes_text(ref) == "10/10"
    half = dataclasses.replace(ref, reevals=trials[:21])  # 5 groups of 4 and one started
    assert episodes_text(half) == "5/10"
    assert "<td>10/10</td>" in runs_section(experiment_of(ref)).replace(' class="l"', "")


def test_the_index_explains_best_and_counts_episodes_as_the_pages_do(tiny_db, tmp_path):
    from gaitopt.experiments.opening import open_store
    from gaitopt.report import html

    with open_store(tiny_db, create=False) as store:
        experiments = data.load_experiments(store)
        pages = [html.Page(e.name, tmp_path / f"{e.name}.html", (), None) for e in experiments]
        index = html._index_html(store, experiments, pages)
    assert "<th>best</th>" in index and "<th>median</th>" in index
    assert html.INDEX_NOTE in index and "Best: the highest mean fitness" in index
    assert "<td>1/1</td>" in index  # the tiny experiment: one episode of one planned


def test_runs_of_one_configuration_with_other_overrides_get_distinct_labels():
    from gaitopt.report.labels import distinct_labels

    runs = [
        ("pgrl-pr[budget_trials=20]", "pgrl-pr", "PR"),
        ("pgrl-pr[budget_trials=40]", "pgrl-pr", "PR"),
        ("pgrl-nopr", "pgrl-nopr", "no PR"),
    ]
    assert distinct_labels(runs) == ["PR [budget_trials=20]", "PR [budget_trials=40]", "no PR"]
    assert distinct_labels([("a", "a", "A"), ("b", "b", "A")]) == ["A (a)", "A (b)"]


def test_a_synthetic_problem_has_no_falls_to_count_apart(base_run):
    rng = np.random.default_rng(11)
    values = around(rng, np.linspace(0.8, 1.2, 10))  # across 1.0, but no d_exp to reach
    run = crafted(base_run, "cliff", values)
    synthetic = dataclasses.replace(run, identity={**run.identity, "problem": {"name": "cliff"}})
    assert box_layout(experiment_of(run)).split
    layout = box_layout(experiment_of(synthetic))
    assert not layout.split and layout.boxes[0].values.size == 40
