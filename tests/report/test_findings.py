"""The paper's findings as tests on stored runs: the verdict rules and the table."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitopt.experiments.opening import open_store
from gaitopt.experiments.protocol import summarize
from gaitopt.experiments.results import RunResult
from gaitopt.report import costs, data, equivalence, findings, stats, team
from tests.report.helpers import findings_of, run_group

E, K, R = 10, 2, 2


def crafted(base, configuration, episode_values, *, done=E):
    """``base`` with E episodes whose K*R re-evaluations are ``episode_values[e]``."""
    trials = []
    for e, values in enumerate(episode_values):
        for i, f in enumerate(values):
            trials.append(
                data.StoredTrial(e * K + i // R, i % R, 1000 * e + i, float(f), None, 0.1 + f)
            )
    identity = {**base.identity, "protocol": {"episodes": E, "top_k": K, "reevals": R}}
    fitness = [t.fitness for t in trials]
    best = max(range(len(episode_values) * K), key=lambda ind: _mean(trials, ind))
    individual = dataclasses.replace(
        next(iter(_individuals(base))), individual=best, episode=best // K
    )
    result = RunResult(configuration, summarize(fitness), individual, _mean(trials, best), R)
    return dataclasses.replace(
        base,
        name=configuration,
        configuration=configuration,
        identity=identity,
        episodes_planned=E,
        episodes_done=done,
        reevals=tuple(trials),
        result=result,
    )


def _mean(trials, individual):
    return float(np.mean([t.fitness for t in trials if t.individual == individual]))


def _individuals(run):
    assert run.result.best is not None
    return [run.result.best]


def episodes_around(rng, centres):
    return [rng.normal(c, 0.01, K * R) for c in centres]


def fig3_runs(base, rng, pr_centres, nopr_centres, **kwargs):
    runs = {"pgrl-pr": crafted(base, "pgrl-pr", episodes_around(rng, pr_centres), **kwargs)}
    runs["pgrl-nopr"] = crafted(base, "pgrl-nopr", episodes_around(rng, nopr_centres))
    return {"fig3": runs}


B1 = next(f for f in findings.PAPER_FINDINGS if f.key == "B1")


def test_a_clear_episode_level_difference_in_the_papers_direction_is_reproduced(base_run):
    rng = np.random.default_rng(0)
    runs = fig3_runs(base_run, rng, np.linspace(1.2, 1.3, E), np.linspace(0.8, 0.9, E))
    [result] = findings.evaluate([B1], runs)
    assert result.verdict == "reproduced"
    # every episode of A above every one of B: the exact p is the smallest possible
    assert result.episodes.p_value == pytest.approx(2.0 / math.comb(2 * E, E))
    assert result.smallest_p == pytest.approx(result.episodes.p_value)
    assert result.a.summary.median > result.b.summary.median
    assert result.a.episode_medians == tuple(data.episode_medians(runs["fig3"]["pgrl-pr"]))


def test_the_opposite_direction_is_contradicted_and_no_difference_is_not_reproduced(base_run):
    rng = np.random.default_rng(1)
    worse = fig3_runs(base_run, rng, np.linspace(0.8, 0.9, E), np.linspace(1.2, 1.3, E))
    assert findings.evaluate([B1], worse)[0].verdict == "contradicted"
    same = np.linspace(1.0, 1.2, E)
    alike = fig3_runs(base_run, rng, same, same[::-1] + 0.001)
    [result] = findings.evaluate([B1], alike)
    assert result.verdict == "not reproduced"
    assert result.episodes.p_holm > stats.ALPHA


def test_holm_adjusts_over_the_comparisons_of_one_group(base_run):
    rng = np.random.default_rng(2)
    runs = fig3_runs(base_run, rng, np.linspace(1.2, 1.3, E), np.linspace(0.8, 0.9, E))
    runs["fig3"]["pgrl-ss-pr"] = crafted(
        base_run, "pgrl-ss-pr", episodes_around(rng, np.linspace(1.0, 1.4, E))
    )
    b4 = next(f for f in findings.PAPER_FINDINGS if f.key == "B4")  # pgrl-ss-pr vs pgrl-pr
    one, two = findings.evaluate([B1, b4], runs)
    assert stats.holm([one.episodes.p_value, two.episodes.p_value]) == [
        one.episodes.p_holm,
        two.episodes.p_holm,
    ]
    assert one.episodes.p_holm == pytest.approx(2 * one.episodes.p_value)  # the smaller p
    alone = findings.evaluate([B1], runs)[0]
    assert alone.episodes.p_holm == alone.episodes.p_value


def test_an_unfinished_or_missing_run_gives_no_verdict(base_run):
    rng = np.random.default_rng(3)
    runs = fig3_runs(base_run, rng, np.linspace(1.2, 1.3, E), np.linspace(0.8, 0.9, E), done=E - 1)
    [result] = findings.evaluate([B1], runs)
    assert result.verdict == "no verdict yet"
    assert "pgrl-pr: 9/10 episodes" in result.note
    del runs["fig3"]["pgrl-nopr"]
    [result] = findings.evaluate([B1], runs)
    assert result.verdict == "no verdict yet" and "pgrl-nopr: no run" in result.note


def test_the_tally_counts_each_verdict_and_names_its_findings(base_run):
    rng = np.random.default_rng(4)
    runs = fig3_runs(base_run, rng, np.linspace(1.2, 1.3, E), np.linspace(0.8, 0.9, E))
    b2, b4 = (next(f for f in findings.PAPER_FINDINGS if f.key == k) for k in ("B2", "B4"))
    results = findings.evaluate([B1, b2, b4], runs)  # B2 and B4 lack a run
    assert [r.verdict for r in results] == ["reproduced", "no verdict yet", "no verdict yet"]
    assert findings.tally(results) == (
        "Of 3 findings: 1 reproduced (B1); 2 no verdict yet (B2, B4)."
    )


def test_the_power_table_sizes_each_tested_comparison_at_its_measured_effect(base_run):
    rng = np.random.default_rng(5)
    same = np.linspace(1.0, 1.2, E)
    runs = fig3_runs(base_run, rng, same + 0.02, same)
    b2 = next(f for f in findings.PAPER_FINDINGS if f.key == "B2")  # lacks its runs
    results = findings.evaluate([B1, b2], runs)
    text = findings.power_table(results)
    [row] = [line for line in text.splitlines() if line.startswith("| B")]
    effect = results[0].episodes.p_a_beats_b
    assert row.startswith("| B1 |") and f"| {effect:.2f} |" in row
    assert f"| {stats.episodes_for_power(effect)} |" in row
    assert findings.power_table(results[1:]) == ""  # nothing tested: no table
    assert "standard deviation of 0.13" in findings.power_note(results)  # 10 against 10


def test_verdict_rules_for_each_claim():
    high, low = [1.0, 1.1, 1.2, 1.3, 1.4], [0.1, 0.2, 0.3, 0.4, 0.5]
    ahead = stats.mann_whitney_u(high, low, exact=True)
    behind = stats.mann_whitney_u(low, high, exact=True)
    none = dataclasses.replace(ahead, p_holm=0.5)
    close = [1.0, 1.01, 1.02, 1.03, 1.04, 1.05, 1.06, 1.07, 1.08, 1.09]
    same = equivalence.tost(close, close, margin=0.5)  # shown: p = 1/184756
    wide = equivalence.tost(close, close, margin=0.001)  # not shown
    assert equivalence.shown(same) and not equivalence.shown(wide)
    assert findings.verdict("ahead", ahead, None)[0] == "reproduced"
    assert findings.verdict("ahead", behind, None)[0] == "contradicted"
    # a claim of no difference is reproduced only where equivalence is shown
    assert findings.verdict("no-difference", none, None, same)[0] == "reproduced"
    assert findings.verdict("no-difference", none, None, wide)[0] == findings.UNDECIDED
    assert findings.verdict("no-difference", ahead, None, wide)[0] == "contradicted"
    # a difference within the margin still is equivalence
    word, note = findings.verdict("no-difference", ahead, None, same)
    assert word == "reproduced" and "the U test finds A ahead" in note
    not_behind = dataclasses.replace(same, one_sided=True)
    assert findings.verdict("not-behind", none, None, not_behind)[0] == "reproduced"
    assert findings.verdict("not-behind", none, None, wide)[0] == findings.UNDECIDED
    assert findings.verdict("not-behind", behind, None, wide)[0] == "contradicted"
    assert findings.verdict("not-behind", ahead, None, wide)[0] == "reproduced"
    with pytest.raises(ValueError):  # an equivalence claim needs its test
        findings.verdict("no-difference", none, None)
    # a difference only the pooled test sees qualifies, never decides
    word, note = findings.verdict("ahead", none, ahead)
    assert word == "not reproduced" and "only the pooled test" in note and "A ahead" in note
    word, note = findings.verdict("no-difference", none, ahead, wide)
    assert word == findings.UNDECIDED and "only the pooled test" in note
    with pytest.raises(ValueError):
        findings.verdict("best-about", ahead, None)


def test_a_best_individual_is_compared_with_the_papers_figure(base_run):
    rng = np.random.default_rng(4)
    run = crafted(base_run, "pso1", episodes_around(rng, np.linspace(1.50, 1.58, E)))
    a9 = next(f for f in findings.PAPER_FINDINGS if f.key == "A9")  # about 1.61
    [result] = findings.evaluate([a9], {"fig2": {"pso1": run}})
    assert abs(run.result.best_mean - 1.58) < 0.05
    assert result.verdict == "reproduced"
    low = crafted(base_run, "pso1", episodes_around(rng, np.linspace(1.2, 1.3, E)))
    [result] = findings.evaluate([a9], {"fig2": {"pso1": low}})
    assert result.verdict == "not reproduced" and "lower" in result.note


def test_busy_seconds_is_the_union_of_the_spans():
    assert data.busy_seconds([]) == 0.0
    assert data.busy_seconds([(0.0, 2.0), (1.0, 3.0), (10.0, 11.0)]) == 4.0
    assert data.busy_seconds([(5.0, 6.0), (0.0, 10.0)]) == 10.0


def test_the_command_prints_a_row_per_finding_and_the_runs(tiny_db, capsys):
    from gaitopt.cli import main

    assert main(["findings", "--db", str(tiny_db)]) == 0
    out = capsys.readouterr().out
    # the tiny experiment is no group of the paper's
    assert (
        "no runs of fig2, fig3, params, peers, confirm, fair, successor, successor-1000, "
        "successor-ablation, successor-first-step, successor-mirrored, confirm-mirrored, "
        "successor-lookahead, confirm-lookahead, successor-wide, successor-clip, "
        "successor-short-race stored yet" in out
    )
    assert main(["findings", "--db", str(tiny_db), "--group", "fig4"]) == 2
    assert "--group 'fig4'" in capsys.readouterr().err


def test_the_table_has_a_row_per_finding(base_run):
    rng = np.random.default_rng(5)
    runs = fig3_runs(base_run, rng, np.linspace(1.2, 1.3, E), np.linspace(0.8, 0.9, E))
    results = findings.evaluate(findings.PAPER_FINDINGS, runs)
    table = findings.markdown_table(results)
    verdicts, notes, numbers = table.split("\n\n")
    keys = [f.key for f in findings.PAPER_FINDINGS]
    for part in (verdicts, numbers):
        rows = part.splitlines()[2:]  # below the header and its rule
        assert [row.split("|")[1].strip() for row in rows] == keys
    assert "**reproduced**" in verdicts.splitlines()[2 + keys.index("B1")]
    # the notes say what qualifies a verdict, one line per finding that has one
    assert all(line.startswith("- ") for line in notes.splitlines())
    assert "- A9: pso1: no run (gaitopt experiment fig2)." in notes  # fig3 only here


FIG3_TOML = """
description = "Fig. 3's names on a synthetic problem: plain PGRL against random search"
[defaults]
budget_trials = 30
problem = { name = "cliff", n_dims = 3 }
protocol = { episodes = 3, top_k = 2, reevals = 2 }
[[configuration]]
name = "pgrl-pr"
optimizer = { method = "pgrl", preset = "pgrl2" }
[[configuration]]
name = "pgrl-nopr"
optimizer = { method = "random" }
"""


def test_the_command_tests_the_stored_runs_of_a_papers_group(tmp_path, capsys):
    db = run_group(tmp_path, "fig3", FIG3_TOML)
    out = findings_of(db, capsys, "--group", "fig3")
    with open_store(db, read_only=True) as store:
        [experiment] = data.load_experiments(store)
    a, b = experiment.run("pgrl-pr"), experiment.run("pgrl-nopr")
    test = stats.mann_whitney_u(data.episode_medians(a), data.episode_medians(b), exact=True)
    table, sizes = out.split("### How many episodes each comparison would need")
    [verdict, row] = [line for line in table.splitlines() if line.startswith("| B1 ")]
    assert f"{a.result.summary.median:.3f} [{a.result.summary.q1:.3f}" in row
    [size] = [line for line in sizes.splitlines() if line.startswith("| B1 ")]
    assert f"| {stats.episodes_for_power(test.p_a_beats_b)} |" in size
    assert f"| 3/3, {test.median_a:.3f} / {test.median_b:.3f} |" in row
    # three episodes each cannot reach 0.05 (2 / C(6, 3) = 0.1): never reproduced
    assert "**not reproduced**" in verdict
    assert "| B4 " in out and "no run" in out  # the configurations this file lacks
    [total] = [line for line in out.splitlines() if line.startswith("| fig3 | **all**")]
    assert f"| {a.n_search + len(a.reevals) + b.n_search + len(b.reevals)} |" in total


PEERS_TOML = """
description = "the team's table on a synthetic problem"
[defaults]
budget_trials = 240
problem = { name = "cliff", n_dims = 3 }
protocol = { episodes = 3, top_k = 2, reevals = 2 }
[[configuration]]
name = "pso2"
optimizer = { method = "pso", preset = "pso2" }
[[configuration]]
name = "random"
optimizer = { method = "random" }
"""


def test_the_teams_table_reads_the_recommendations_at_200_and_at_the_budget(tmp_path, capsys):
    from gaitopt.cli import main
    from gaitopt.experiments import reevaluate

    db = run_group(tmp_path, "peers", PEERS_TOML)
    before = findings_of(db, capsys)  # the protocol's own: the K best at the budget only
    # the K best at the budget, read by the median and by the mean of their K*R walks
    assert len([line for line in before.splitlines() if line.startswith("| 2")]) == 4
    assert "| 240 | the protocol's K best (median) | pso2 " in before
    assert "| 240 | the protocol's K best (mean) | pso2 " in before
    assert team.READING_NOTE in before
    config = tmp_path / "peers.toml"  # written by run_group
    again = ["reevaluate", "--db", str(db), "--group", str(config), "--at", "200", "240"]
    assert main([*again, "--quiet"]) == 0
    capsys.readouterr()
    assert main(["findings", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    table = out.split("## Which method should a team use")[1].split("Not yet re-evaluated")[0]
    rows = [line for line in table.splitlines() if line.startswith("| 2")]
    # two methods x three readings x two budgets, each reading and budget with one leader;
    # random search's own rule is its recommendation, but PSO's is not stored: no own rule
    assert len(rows) == 12 and sum("**leader**" in row for row in rows) == 6
    assert "| its own rule |" not in out and "### Each method" not in out
    with open_store(db, read_only=True) as store:
        rec = reevaluate.reevaluated(store, "pso2", "recommended", 200)
        top = reevaluate.reevaluated(store, "pso2", "top-k", 240)
    values = team.episode_values("recommended", rec)
    assert len(values) == 3 and values[0] == pytest.approx(
        np.mean([r.fitness for r in rec if r.episode == 0])
    )
    assert team.episode_values("top-k", top) == pytest.approx(
        tuple(np.median([r.fitness for r in top if r.episode == e]) for e in range(3))
    )
    means = team.episode_values("top-k-mean", top)
    assert means == pytest.approx(
        tuple(np.mean([r.fitness for r in top if r.episode == e]) for e in range(3))
    )
    [row] = [r for r in rows if r.startswith("| 240 | the protocol's K best (mean) | pso2 ")]
    falls = sum(r.fell for r in top)
    assert f"{np.median(means):.3f} [" in row and f"| {falls} of {len(top)} |" in row
    [row] = [r for r in rows if r.startswith("| 200 | its recommendation | pso2 ")]
    assert f"{np.median(values):.3f} [" in row
    # the chooser's own estimate against what its gait did again: the winner's curse
    assert all(r.chosen_mean is not None for r in rec + top)
    optimism = team.estimate_optimism(rec)
    by_hand = np.median(
        [
            np.mean([r.chosen_mean for r in rec if r.episode == e])
            - np.mean([r.fitness for r in rec if r.episode == e])
            for e in range(3)
        ]
    )
    assert optimism == pytest.approx(by_hand)
    assert f"| {optimism:+.3f} |" in row
    # the runs table adds what reevaluate cost, which its other columns leave out
    assert "gaitopt reevaluate: trials, core-hours" not in before
    runs = out.split("## The runs")[1].splitlines()
    assert runs[2].endswith("| gaitopt reevaluate: trials, core-hours |")
    with open_store(db, read_only=True) as store:
        extra = store.extra_reevals("pso2")
    hours = sum(r.duration_s for r in extra) / 3600.0
    [pso2] = [line for line in runs if line.startswith("| peers | pso2 |")]
    assert pso2.endswith(f"| {len(extra)}, {hours:.2f} |") and len(extra) > 0


def test_comparisons_still_waiting_for_their_runs_count_in_the_family(base_run):
    rng = np.random.default_rng(6)
    runs = fig3_runs(base_run, rng, np.linspace(1.2, 1.3, E), np.linspace(0.8, 0.9, E))
    results = {r.finding.key: r for r in findings.evaluate(findings.PAPER_FINDINGS, runs)}
    family = sum(f.is_comparison and f.group == "fig3" for f in findings.PAPER_FINDINGS)
    assert family == 7
    b1 = results["B1"].episodes
    assert b1.p_holm == pytest.approx(min(1.0, family * b1.p_value))
    assert "Holm over its 7 comparisons (1 with values" in findings.family_note(
        list(results.values())
    )


def test_the_runs_table_counts_the_falls_among_the_reevaluations(base_run):
    rng = np.random.default_rng(7)
    run = crafted(base_run, "pgrl-pr", episodes_around(rng, np.linspace(1.2, 1.3, E)))
    fallen = tuple(dataclasses.replace(t, fell=i % 4 == 0) for i, t in enumerate(run.reevals))
    run = dataclasses.replace(run, reevals=fallen)
    experiment = data.Experiment("fig3", "", "fig3.toml", (run,))
    [cost] = costs.run_costs([experiment])
    assert (cost.reeval_falls, cost.reevals) == (sum(t.fell for t in fallen), E * K * R)
    assert f"| {cost.reeval_falls} of {E * K * R} |" in costs.costs_table([experiment])


def test_the_runs_table_gives_the_hand_tuned_reference_no_episodes(base_run):
    rng = np.random.default_rng(8)
    run = crafted(base_run, "pgrl-pr", episodes_around(rng, np.linspace(1.2, 1.3, E)))
    identity = {**run.identity, "optimizer": {"method": "reference", "preset": None}}
    reference = dataclasses.replace(run, configuration="hand-tuned", identity=identity)
    experiment = data.Experiment("fig2", "", "fig2.toml", (run, reference))
    table = costs.costs_table([experiment]).splitlines()
    assert next(line for line in table if "| hand-tuned |" in line).startswith(
        "| fig2 | hand-tuned | no search |"
    )
    assert next(line for line in table if "| pgrl-pr |" in line).startswith(
        f"| fig2 | pgrl-pr | {E}/{E} |"
    )


def test_findings_compares_race_cma_with_the_best_peer_of_its_group(tmp_path, capsys):
    db = run_group(
        tmp_path,
        "peers",
        PEERS_TOML.replace(
            '[[configuration]]\nname = "random"\noptimizer = { method = "random" }\n', ""
        )
        + '[[configuration]]\nname = "race-cma"\noptimizer = { method = "race-cma" }\n',
    )
    out = findings_of(db, capsys)
    own = out.split("### gaitopt's own method (race-cma) against the best of the others")[1]
    row = next(line for line in own.splitlines() if line.startswith("| 240 |"))
    # the group is the peers, so pso2 is the best peer and there is no paper method
    assert "| pso2: " in row and row.endswith(" | – | – |")


def params_experiment(base, rng, centres, *, unfinished=()):
    """A params group: P1 with episodes around 1.0 to 1.1, the others around ``centres``."""
    ref = np.linspace(1.0, 1.1, E)
    runs = [crafted(base, "P1", episodes_around(rng, ref))]
    for name, shift in centres.items():
        done = E - 1 if name in unfinished else E
        runs.append(crafted(base, name, episodes_around(rng, ref + shift), done=done))
    return data.Experiment("params", "", "params.toml", tuple(runs))


def test_every_parameter_set_is_read_against_p1_with_holm_over_the_table(base_run):
    rng = np.random.default_rng(7)
    centres = {"P1+a": 0.5, "P1-b": -0.5, "P1-c": 0.0005, "P1+d": 0.5}
    experiment = params_experiment(base_run, rng, centres, unfinished={"P1+d"})
    ref, rows = findings.against_reference(experiment)
    assert ref.configuration == "P1"
    by_name = {r.side.configuration: r for r in rows}
    assert list(by_name) == list(centres)  # the file's order, P1 left out
    assert by_name["P1+a"].reading == "ahead of P1"
    assert by_name["P1-b"].reading == "behind P1"
    assert by_name["P1-c"].reading == "level with P1"
    assert by_name["P1+d"].reading == "no reading yet"
    assert "P1+d: 9/10 episodes" in by_name["P1+d"].note
    # Holm over the table's four comparisons, the unfinished one's tested all the same
    raw = [by_name[n].episodes.p_value for n in centres]
    assert [by_name[n].episodes.p_holm for n in centres] == pytest.approx(stats.holm(raw))
    assert by_name["P1+a"].episodes.p_holm == pytest.approx(
        min(1.0, 4 * by_name["P1+a"].episodes.p_value)
    )
    # P1-b's episodes lie below every one of P1's
    assert by_name["P1-b"].episodes.p_a_beats_b == 0.0


def test_a_set_without_two_episodes_waits_and_counts_as_p_one_in_the_family(base_run):
    rng = np.random.default_rng(8)
    experiment = params_experiment(base_run, rng, {"P1+a": 0.5})
    one_episode = crafted(base_run, "P1-x", episodes_around(rng, [1.0]), done=1)
    experiment = dataclasses.replace(experiment, runs=(*experiment.runs, one_episode))
    _, rows = findings.against_reference(experiment)
    a, x = rows
    assert x.episodes is None and x.reading == "no reading yet"
    assert a.episodes.p_holm == pytest.approx(min(1.0, 2 * a.episodes.p_value))


def test_the_findings_page_has_the_params_table_only_with_the_params_group(base_run):
    rng = np.random.default_rng(9)
    experiment = params_experiment(base_run, rng, {"P1+a": 0.5})
    text = findings.page([experiment], [])
    assert "## Sec. VIII-C: every parameter set against P1" in text
    row = next(line for line in text.splitlines() if line.startswith("| P1+a |"))
    assert "**ahead of P1**" in row
    assert "Holm over this table's 1 comparisons" in text
    fig3 = data.Experiment("fig3", "", "fig3.toml", (crafted(base_run, "pgrl-pr", [[1.0] * 4]),))
    assert "Sec. VIII-C" not in findings.page([fig3], [])


def test_the_params_table_is_one_line_while_no_set_has_values(base_run):
    rng = np.random.default_rng(10)
    experiment = params_experiment(base_run, rng, {"P1+a": 0.5, "P1-b": 0.0})
    empty = [  # as a store mid-search: no re-evaluations, so no summary
        dataclasses.replace(
            r, reevals=(), episodes_done=0, result=dataclasses.replace(r.result, summary=None)
        )
        for r in experiment.runs
    ]
    text = findings.page([dataclasses.replace(experiment, runs=tuple(empty))], [])
    section = text.split("## Sec. VIII-C: every parameter set against P1\n\n")[1]
    section = section.split("## The runs")[0]
    assert section.startswith("Nothing to read yet: no run of params has finished an episode")
    assert "P1+a" not in section and "|" not in section


def test_the_teams_table_shows_each_method_by_its_own_rule_and_by_the_common_rule(tmp_path, capsys):
    from gaitopt.cli import main
    from gaitopt.experiments import reevaluate

    db = run_group(tmp_path, "peers", PEERS_TOML)
    config = tmp_path / "peers.toml"
    at = ["--at", "200", "240"]
    base = ["reevaluate", "--db", str(db), "--group", str(config), *at, "--quiet"]
    assert main(base) == 0  # recommended and top-k: the fair rules are still missing
    out = findings_of(db, capsys)
    note = out.split("Not yet re-evaluated, so missing from the tables above:")[1]
    note = note.split("\n## ")[0]
    with open_store(db, read_only=True) as store:
        infos = store.runs()
        own = sum(reevaluate.missing_trials(store, i, "own", [200, 240]) for i in infos)
        common = sum(reevaluate.missing_trials(store, i, "common", [200, 240]) for i in infos)
    # PSO's own output is not its recommendation: 3 episodes x 2 budgets x R = 2
    assert (own, common) == (12, 24)
    assert f"its own rule (peers): {own} re-evaluations missing" in note
    assert f"the common rule (peers): {common} re-evaluations missing" in note
    assert "`gaitopt reevaluate --group peers --kind own --at 200 240`" in note
    assert "`gaitopt reevaluate --group peers --kind common --at 200 240`" in note
    assert "recommendation" not in note and "K best" not in note  # those are all stored
    assert main([*base, "--kind", "own", "common"]) == 0
    out = findings_of(db, capsys)
    assert "Not yet re-evaluated" not in out
    rules = out.split("### Each method by its own rule and by one rule for all")[1]
    rules = rules.split("\n\n")[1].splitlines()
    assert rules[0] == "| budget | method | its recommendation | its own rule | the common rule |"
    assert len(rules) == 2 + 2 * 2  # a row per budget and method
    with open_store(db, read_only=True) as store:
        for run in ("pso2", "random"):
            for n in (200, 240):
                values = {
                    kind: team.episode_values(kind, reevaluate.reevaluated(store, run, kind, n))
                    for kind in team.RULES
                }
                [row] = [r for r in rules if r.startswith(f"| {n} | {run} |")]
                cells = row.split(" | ")[2:]
                for kind, cell in zip(team.RULES, cells, strict=True):
                    assert cell.startswith(f"{np.median(values[kind]):.3f} ["), (run, kind)
                if run == "random":  # its own rule is its recommendation: the same walks
                    assert values["own"] == values["recommended"]
    assert team.RULES_NOTE in out
    table = out.split("## Which method should a team use")[1].split("### Each method")[0]
    for kind in ("its own rule", "the common rule"):
        mine = [r for r in table.splitlines() if f"| {kind} |" in r]
        assert len(mine) == 4 and sum("**leader**" in r for r in mine) == 2
