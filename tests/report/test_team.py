"""Which method a team should use: the leader and the tests against it, the best peer
and the best paper method against gaitopt's own, the falls and the winner's curse."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitopt.experiments.opening import open_store
from gaitopt.report import stats, team

E = 10  # episodes per method


def test_team_tests_compare_each_method_with_the_leader():
    a = team.TeamEntry("a", "recommended", 200, (1.0, 1.1, 1.2, 1.3))
    b = team.TeamEntry("b", "recommended", 200, (0.1, 0.2, 0.3, 0.4))
    c = team.TeamEntry("c", "recommended", 200, (0.9, 1.0, 1.1, 1.2))
    tests = team.team_tests([b, a, c])
    assert [t.entry.run for t in tests] == ["a", "b", "c"]
    assert tests[0].test is None and all(t.leader is a for t in tests)
    raw = [stats.mann_whitney_u(x.values, a.values, exact=True).p_value for x in (b, c)]
    assert [t.test.p_holm for t in tests[1:]] == stats.holm(raw)


def test_team_summary_names_the_leader_those_behind_it_and_those_level():
    values = np.linspace(1.40, 1.49, E)
    leader = team.TeamEntry("lead", "top-k", 1000, tuple(values))
    behind = team.TeamEntry("slow", "top-k", 1000, tuple(values - 0.2))
    level = team.TeamEntry("near", "top-k", 1000, tuple(values - 0.001))
    early = team.TeamEntry("slow", "recommended", 200, tuple(values - 0.1))
    tests = {t.entry.run: t for t in team.team_tests([behind, leader, level])}
    assert tests["slow"].test.p_holm < stats.ALPHA <= tests["near"].test.p_holm
    lines = team.team_summary([behind, leader, level, early]).splitlines()
    assert lines == [
        "- 1000 trials, the protocol's K best (median): **lead** leads "
        f"(median {leader.median:.3f}); "
        "behind it: slow; not separated from it: near.",
        f"- 200 trials, its recommendation: **slow** leads (median {early.median:.3f}); "
        "behind it: none; not separated from it: none.",
    ]


def test_own_method_is_tested_against_the_best_peer_and_the_best_paper_method():
    values = np.linspace(1.40, 1.49, E)

    def entry(run, group, shift, kind="recommended", n=200):
        return team.TeamEntry(run, kind, n, tuple(values + shift), group)

    own = entry("race-cma", "peers", 0.0)
    cma, tpe = entry("cmaes", "peers", -0.05), entry("optuna-tpe", "peers", -0.3)
    pso, rnd = entry("pso1", "fig2", -0.2), entry("random", "fig2", -0.4)
    late = entry("race-cma", "peers", 0.0, kind="top-k", n=1000)
    [c, d] = team.own_comparisons([tpe, cma, own, pso, rnd, late])
    assert (c.own, c.peer, c.paper) == (own, cma, pso)
    raw = [stats.mann_whitney_u(own.values, b.values, exact=True).p_value for b in (cma, pso)]
    assert [c.versus_peer.p_holm, c.versus_paper.p_holm] == stats.holm(raw)
    assert c.versus_paper.p_a_beats_b == 1.0
    # at 1000 trials only race-cma itself has values: nothing to test it against
    assert (d.own, d.peer, d.paper, d.versus_peer) == (late, None, None, None)
    table = team.own_table([tpe, cma, own, pso, rnd, late]).splitlines()
    assert table[2].startswith(f"| 200 | its recommendation | {own.median:.3f} | cmaes: ")
    assert table[3].endswith("| – | – | – | – |")
    assert team.own_table([cma, pso]) == ""


def test_the_teams_table_counts_the_falls_of_the_chosen_gaits(tiny_db, tmp_path):
    import shutil
    import sqlite3

    from gaitopt.experiments import reevaluate

    db = tmp_path / "fallen.sqlite"
    shutil.copyfile(tiny_db, db)
    with sqlite3.connect(db) as conn:  # one re-evaluation falls, one blows up
        rows = conn.execute(
            "SELECT rowid FROM trials WHERE run='pgrl-pr' AND phase='reeval' ORDER BY rowid"
        ).fetchall()
        conn.execute("UPDATE trials SET fell=1 WHERE rowid=?", rows[0])
        conn.execute("UPDATE trials SET fell=0, reason='unstable' WHERE rowid=?", rows[-1])
    with open_store(db, read_only=True) as store:
        budget = next(i for i in store.runs() if i.name == "pgrl-pr").identity["budget_trials"]
        top = reevaluate.reevaluated(store, "pgrl-pr", "top-k", budget)
        other = reevaluate.reevaluated(store, "pgrl-nopr", "top-k", budget)
        means = {i.episode_mean for i in store.individuals("pgrl-pr")}
    assert {r.chosen_mean for r in top} == means  # the K best's means over their search
    assert len(top) == len(rows) and sum(r.fell for r in top) == 2
    assert not any(r.fell for r in other)
    entry = team.TeamEntry("pgrl-pr", "top-k", budget, (1.2, 1.3), "fig2", 2, len(top))
    [row] = team.team_table([entry]).splitlines()[2:]
    assert f"| 2 of {len(top)} | – | **leader** |" in row  # no estimate given: none shown


def test_estimate_optimism_leaves_out_episodes_without_an_estimate():
    from gaitopt.experiments.reevaluate import Reevaluated

    def rows(episode, estimate, values):
        return [
            Reevaluated(episode, 0, i, (0.5,), v, False, estimate) for i, v in enumerate(values)
        ]

    lucky = rows(0, 1.5, [1.2, 1.4]) + rows(1, 1.4, [1.3, 1.3]) + rows(2, 1.0, [1.0, 1.2])
    assert team.estimate_optimism(lucky) == pytest.approx(0.1)  # median of 0.2, 0.1, -0.1
    assert team.estimate_optimism(rows(0, None, [1.0]) + rows(1, math.nan, [1.0])) is None
    some = rows(0, None, [1.0]) + rows(1, 1.5, [1.0, 1.2])
    assert team.estimate_optimism(some) == pytest.approx(0.4)


def test_a_configuration_of_own_method_with_another_budget_is_own_not_a_peer():
    values = np.linspace(1.40, 1.49, E)

    def entry(run, shift, method):
        return team.TeamEntry(
            run, "recommended", 200, tuple(values + shift), "peers", method=method
        )

    read_off = entry("race-cma", 0.0, "race-cma")
    own_200 = entry("race-cma-200", 0.1, "race-cma")  # budget 200: it races its last trials
    cma = entry("cmaes", -0.05, "cmaes")
    rows = team.own_comparisons([read_off, own_200, cma])
    assert [r.own for r in rows] == [read_off, own_200]
    assert all(r.peer is cma for r in rows)  # never the best "peer" of the other
    table = team.own_table([read_off, own_200, cma]).splitlines()
    assert table[3].startswith(f"| 200 | its recommendation | race-cma-200: {own_200.median:.3f} |")


def test_the_k_best_are_read_by_the_median_and_by_the_mean_with_their_falls():
    from gaitopt.experiments.reevaluate import Reevaluated

    # one episode: 10 walks, 4 of them falls (fitness 0.3): the median stays at the
    # walks that do not fall, the mean counts the falls
    walks = [1.4, 1.41, 1.42, 1.43, 1.44, 1.45, 0.3, 0.3, 0.3, 0.3]
    rows = [Reevaluated(0, i // 2, i % 2, (0.0,), f, f < 1.0, 1.5) for i, f in enumerate(walks)]
    median, mean = team.entries_of(
        "top-k", rows, run="r", at_trials=200, group="fig2", method="pgrl"
    )
    assert (median.kind, mean.kind) == ("top-k", "top-k-mean")
    assert median.values == pytest.approx((np.median(walks),)) and median.values[0] > 1.0
    assert mean.values == pytest.approx((np.mean(walks),)) and mean.values[0] < 1.0
    assert (median.falls, mean.falls, mean.reevals) == (4, 4, 10)
    [rec] = team.entries_of("recommended", rows, run="r", at_trials=200, group="", method="")
    assert rec.values == mean.values
    assert team.entries_of("top-k", [], run="r", at_trials=200, group="", method="") == []
    with pytest.raises(ValueError):
        team.episode_values("top-k-median", rows)
    two = rows + [dataclasses.replace(r, episode=1) for r in rows]  # the table wants two
    table = team.team_table(
        team.entries_of("top-k", two, run="r", at_trials=200, group="fig2", method="pgrl")
    )
    assert "the protocol's K best (median)" in table and "the protocol's K best (mean)" in table
    assert table.count("| 8 of 20 |") == 2  # the falls beside each reading


def test_the_rules_table_puts_each_methods_rules_side_by_side_with_the_tests():
    values = np.linspace(1.0, 1.09, E)

    def entry(run, kind, shift, at=200, falls=0):
        return team.TeamEntry(run, kind, at, tuple(values + shift), "fig2", falls, 10 * E)

    rec = [entry("pgrl", "recommended", 0.0), entry("pso1", "recommended", 0.5)]
    assert team.rules_table(rec) == ""  # neither fair rule has values yet
    own = [entry("pgrl", "own", 0.5, falls=3), entry("pso1", "own", 0.0)]
    common = [entry("pgrl", "common", 0.2)]
    top = [entry("pgrl", "top-k", 0.9)]  # not a rule of one gait: not a column
    lines = team.rules_table(rec + own + common + top).splitlines()
    assert lines[0] == "| budget | method | its recommendation | its own rule | the common rule |"
    assert len(lines) == 4
    pgrl, pso = lines[2], lines[3]
    [versus] = [t for t in team.team_tests(rec) if t.test is not None]
    assert pgrl == (
        f"| 200 | pgrl | {np.median(values):.3f} [0 of {10 * E} fell] (behind, p "
        f"{stats.format_p(versus.test.p_holm)}) | {np.median(values) + 0.5:.3f} [3 of "
        f"{10 * E} fell] **leader** | {np.median(values) + 0.2:.3f} [0 of {10 * E} fell] "
        "**leader** |"
    )
    assert pso.endswith("| – |")  # no common rule stored for PSO


def test_the_missing_note_names_the_command_and_its_cost():
    note = team.missing_note(
        [("fig2", "own", (200, 1000), 1000, 0.178), ("peers", "own", (200, 1000), 0, 0.0)]
    )
    assert note.splitlines()[2] == (
        "- its own rule (fig2): 1000 re-evaluations missing, about 0.18 core-hours at the "
        "runs' mean re-evaluation time: `gaitopt reevaluate --group fig2 --kind own --at "
        "200 1000` (with this page's --db; `--dry-run` first says the same)"
    )
    assert len(note.splitlines()) == 3  # nothing missing for the peers: no line
    assert team.missing_note([("fig2", "common", (200,), 0, 0.0)]) == ""


def test_the_fair_rules_are_read_as_the_mean_of_their_walks():
    from gaitopt.experiments.reevaluate import Reevaluated

    rows = [
        Reevaluated(e, 0, r, (0.0,), 1.0 + e + 0.1 * r, False, 1.2)
        for e in range(2)
        for r in range(2)
    ]
    for kind in ("own", "common"):
        [entry] = team.entries_of(kind, rows, run="r", at_trials=200, group="fig2", method="pgrl")
        assert entry.values == pytest.approx((1.05, 2.05)) and entry.kind == kind
    assert (team.chosen_by("own"), team.chosen_by("common")) == ("its own rule", "the common rule")


def test_a_fair_rule_is_shown_for_every_method_or_for_none():
    values = tuple(np.linspace(1.0, 1.09, E))

    def entry(run, kind, at):
        return team.TeamEntry(run, kind, at, values, "fig2")

    entries = [
        entry("pgrl", "recommended", 200),
        entry("race-cma", "recommended", 200),
        entry("race-cma", "own", 200),  # its own rule is its recommendation: always there
        entry("pgrl", "recommended", 1000),
        entry("pgrl", "own", 1000),
        entry("pgrl", "common", 200),
        entry("race-cma", "common", 200),
    ]
    kept = team.complete_rules(entries)
    # own at 200 lacks PGRL's: left out; own at 1000 and common at 200 are complete
    assert [(e.run, e.kind, e.at_trials) for e in kept] == [
        (e.run, e.kind, e.at_trials) for e in entries if (e.kind, e.at_trials) != ("own", 200)
    ]
