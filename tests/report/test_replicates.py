"""One configuration run twice: found by identity, tested as a finding, unadjusted."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitopt.experiments.opening import open_store
from gaitopt.report import data, replicates, stats
from tests.report.helpers import findings_of, run_group

from .test_findings import E, crafted, episodes_around


def named(base, configuration, values, **kwargs):
    """A crafted run whose stored identity carries its own name, as a real run's does."""
    run = crafted(base, configuration, values, **kwargs)
    return dataclasses.replace(run, identity={**run.identity, "name": configuration})


def experiment(group, *runs):
    return data.Experiment(group, "", f"{group}.toml", tuple(runs))


def test_two_identities_are_one_configuration_when_only_the_name_differs():
    a = {"name": "pgrl2", "budget_trials": 1000, "optimizer": {"method": "pgrl"}}
    assert replicates.same_configuration(a, {**a, "name": "P1"})
    assert not replicates.same_configuration(a, {**a, "budget_trials": 200})
    assert not replicates.same_configuration(a, {**a, "optimizer": {"method": "pso"}})


def test_pairs_are_one_configuration_in_two_groups_never_within_one(base_run):
    values = episodes_around(np.random.default_rng(1), np.linspace(1.0, 1.1, E))
    twin = named(base_run, "twin", values)
    other = dataclasses.replace(
        named(base_run, "other", values), identity={**twin.identity, "budget_trials": 7}
    )
    fig2 = experiment("fig2", named(base_run, "pgrl2", values), other)
    params = experiment("params", named(base_run, "P1", values), twin)
    found = [(a.name, ga, b.name, gb) for (ga, a), (gb, b) in replicates.pairs([fig2, params])]
    # pgrl2 pairs with P1 and with twin, across the groups; P1 and twin share a group
    assert found == [("pgrl2", "fig2", "P1", "params"), ("pgrl2", "fig2", "twin", "params")]


def test_the_tests_are_a_findings_tests_without_adjustment(base_run):
    rng = np.random.default_rng(2)
    centres = np.linspace(1.0, 1.1, E)
    a = named(base_run, "pgrl2", episodes_around(rng, centres))
    b = named(base_run, "P1", episodes_around(rng, centres + 0.5))
    [r] = replicates.replicates([experiment("fig2", a), experiment("params", b)])
    expected = stats.mann_whitney_u(
        data.episode_medians(a), data.episode_medians(b), exact=True
    ).p_value
    assert r.episodes.p_value == pytest.approx(expected)
    assert r.episodes.p_holm == r.episodes.p_value  # one control: nothing to adjust over
    assert r.episodes.p_a_beats_b == 0.0  # every episode of a lies below every one of b
    assert r.reading == "separated by the episodes"
    row = next(line for line in replicates.table([r]).splitlines() if line.startswith("| pgrl2"))
    assert "| pgrl2 (fig2) | P1 (params) |" in row and "**separated by the episodes**" in row


def test_the_reading_follows_the_episodes_and_names_a_pooled_only_separation():
    level = stats.mann_whitney_u(np.arange(10.0), np.arange(10.0) + 0.5, exact=True)
    apart = stats.mann_whitney_u(np.arange(10.0), np.arange(10.0) + 20, exact=True)
    pooled_apart = stats.mann_whitney_u(np.arange(100.0), np.arange(100.0) + 50)
    pooled_level = stats.mann_whitney_u(np.arange(100.0), np.arange(100.0) + 1)
    assert level.p_value > 0.05 and pooled_apart.p_value < 0.05 < pooled_level.p_value
    assert replicates.reading(level, pooled_apart) == "separated by the pooled test only"
    assert replicates.reading(level, pooled_level) == "level"
    assert replicates.reading(apart, pooled_level) == "separated by the episodes"


def test_an_unfinished_run_gives_no_reading_and_says_which(base_run):
    rng = np.random.default_rng(3)
    centres = np.linspace(1.0, 1.1, E)
    a = named(base_run, "pgrl2", episodes_around(rng, centres))
    b = named(base_run, "P1", episodes_around(rng, centres), done=E - 1)
    [r] = replicates.replicates([experiment("fig2", a), experiment("params", b)])
    assert r.reading == "no reading yet"
    assert r.note == f"P1: {E - 1}/{E} episodes"


GROUP_TOML = """
description = "{name} on a synthetic problem"
[defaults]
budget_trials = 40
problem = {{ name = "cliff", n_dims = 3 }}
protocol = {{ episodes = 2, top_k = 2, reevals = 2 }}
[[configuration]]
name = "{name}"
optimizer = {{ method = "random" }}
"""


def test_findings_prints_the_control_when_two_groups_share_a_configuration(tmp_path, capsys):
    db = tmp_path / "study.sqlite"
    for group, name in (("fig2", "random"), ("peers", "random-again")):
        run_group(tmp_path, group, GROUP_TOML.format(name=name), db)
    out = findings_of(db, capsys)
    section = out.split(f"## {replicates.HEADING}")[1].split("\n## ")[0]
    [row] = [line for line in section.splitlines() if line.startswith("| random (fig2)")]
    assert "| random-again (peers) |" in row
    with open_store(db, read_only=True) as store:
        runs = {r.name: r for e in data.load_experiments(store) for r in e.runs}
    a, b = runs["random"], runs["random-again"]
    test = stats.mann_whitney_u(data.episode_medians(a), data.episode_medians(b), exact=True)
    assert f"| 2/2, {test.median_a:.3f} / {test.median_b:.3f} |" in row
    # two searches, new seeds: their re-evaluations differ
    assert a.reeval_fitness != b.reeval_fitness
