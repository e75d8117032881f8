"""Equal footing at 200 trials (group fair): the pre-registered test and its group."""

from __future__ import annotations

import numpy as np

from gaitopt.experiments import config as cfg
from gaitopt.report import fair, stats, team

HIGH = tuple(1.40 + 0.005 * i for i in range(10))
LOW = tuple(1.20 + 0.005 * i for i in range(10))
MIXED = tuple(1.38 + 0.01 * i for i in range(10))  # overlaps HIGH


def entry(run, values, kind="recommended", at_trials=fair.AT_TRIALS, group=fair.GROUP):
    return team.TeamEntry(run, kind, at_trials, values, group=group, falls=1, reevals=100)


def finished():
    return {name: (10, 10) for name in (fair.OWN, *(n for _, n in fair.OTHERS))}


def others(values):
    return [entry(name, values) for _, name in fair.OTHERS]


def test_race_cma_ahead_of_all_six_leads_and_holm_runs_over_the_six():
    rows = fair.pairs([entry(fair.OWN, HIGH), *others(LOW)], finished())
    assert [r.reading for r in rows] == ["race-cma ahead"] * 6
    raw = stats.mann_whitney_u(HIGH, LOW, exact=True).p_value
    assert all(r.test.p_holm == min(1.0, 6 * raw) for r in rows)
    assert fair.overall(rows) == "race-cma leads"


def test_one_method_level_is_not_a_lead_and_one_ahead_puts_race_cma_behind():
    level = others(LOW)
    level[3] = entry("fair-pso1", MIXED)
    rows = fair.pairs([entry(fair.OWN, HIGH), *level], finished())
    assert rows[3].reading == "level" and fair.overall(rows) == "not shown to lead"
    behind = fair.pairs([entry(fair.OWN, LOW), *others(HIGH)], finished())
    assert behind[0].reading == "race-cma behind"
    assert fair.overall(behind) == "race-cma behind"


def test_no_verdict_until_every_run_is_finished_and_re_evaluated():
    episodes = finished()
    episodes["fair-pgrl"] = (4, 10)
    del episodes["fair-random"]
    entries = [entry(fair.OWN, HIGH), *others(LOW)[1:5]]  # fair-pgrl and -random missing
    rows = {r.other: r for r in fair.pairs(entries, episodes)}
    assert rows["fair-pgrl"].note == "fair-pgrl: 4/10 episodes"
    assert "fair-random: no run (gaitopt experiment fair)" in rows["fair-random"].note
    assert rows["fair-pgrl1"].reading == "race-cma ahead"
    assert fair.overall(list(rows.values())) == "no verdict yet"
    # a run finished but not re-evaluated waits for gaitopt reevaluate
    [first, *_] = fair.pairs([entry(fair.OWN, HIGH[:5]), *others(LOW)], finished())
    assert "fair-race-cma: 5/10 recommendations re-evaluated" in first.note
    # other groups, budgets and readings do not count
    stray = [entry(fair.OWN, HIGH, group="peers"), entry(fair.OWN, HIGH, kind="top-k-mean")]
    assert all(r.test is None for r in fair.pairs([*stray, *others(LOW)], finished()))


def test_the_table_has_a_row_per_method_and_the_overall_verdict():
    rows = fair.pairs([entry(fair.OWN, HIGH), *others(LOW)], finished())
    text = fair.table(rows)
    assert text.count("| **race-cma ahead** |") == 6
    assert f"fair-race-cma: {np.median(HIGH):.3f}" in text
    assert text.endswith("Overall: **race-cma leads**.")


def test_the_group_starts_every_method_from_the_hand_tuned_gait_at_200_trials():
    group = cfg.builtin_groups()[fair.GROUP]
    by_name = {c.name: c for c in group.configurations}
    assert set(by_name) == {fair.OWN, *(n for _, n in fair.OTHERS)}
    for c in group.configurations:
        assert c.start == "hand-tuned" and c.budget_trials == fair.AT_TRIALS
        assert c.parameter_set == cfg.builtin_groups()["fig2"].configurations[0].parameter_set
        assert (c.protocol.episodes, c.protocol.top_k, c.protocol.reevals) == (10, 10, 10)
    for name in ("fair-pso1", "fair-pso2", "fair-random"):  # seeded around the start
        assert by_name[name].optimizer.settings_dict() == {"start_spread": 0.05}
    # the spread is race-cma's own first step size
    from gaitopt.optim import registry

    assert registry.make_settings("race-cma").sigma0 == 0.05
    # the trial is the team table's (fig2's)
    fig2 = {c.name: c for c in cfg.builtin_groups()["fig2"].configurations}
    assert by_name["fair-pgrl"].trial == fig2["pgrl"].trial
    assert by_name["fair-pso1"].optimizer.preset == fig2["pso1"].optimizer.preset


FAIR_TOML = f"""
description = "the fair group's methods on a synthetic problem"
[defaults]
budget_trials = 200
start = "hand-tuned"
problem = {{ name = "cliff", n_dims = 3 }}
protocol = {{ episodes = 2, top_k = 2, reevals = 2 }}
[[configuration]]
name = "{fair.OWN}"
optimizer = {{ method = "race-cma" }}
[[configuration]]
name = "fair-pso1"
optimizer = {{ method = "pso", preset = "pso1", settings = {{ start_spread = 0.05 }} }}
[[configuration]]
name = "fair-random"
optimizer = {{ method = "random", settings = {{ start_spread = 0.05 }} }}
"""


def test_findings_reads_the_group_and_a_seeded_swarm_starts_at_the_start(tmp_path, capsys):
    from gaitopt.cli import main
    from gaitopt.experiments.objectives import start_vector
    from gaitopt.experiments.opening import open_store
    from tests.report.helpers import findings_of, run_group

    db = run_group(tmp_path, fair.GROUP, FAIR_TOML)
    group = cfg.resolve(str(tmp_path / "fair.toml"))
    x0 = start_vector(next(c for c in group.configurations if c.name == "fair-pso1"))
    with open_store(db, read_only=True) as store:
        [info] = [r for r in store.runs() if r.name == "fair-pso1"]
        trials = store.search_trials("fair-pso1", 0)
    assert info.identity["resolved_optimizer_settings"]["start_spread"] == 0.05
    # the first particle is the start itself; the rest of the first swarm lies near it
    np.testing.assert_allclose(trials[0].x, x0)
    first_swarm = np.array([trials[i].x for i in range(30)])  # J = 10, three trials each
    assert np.max(np.abs(first_swarm - x0)) < 0.3
    out = findings_of(db, capsys)
    section = out.split(f"## {fair.HEADING}")[1].split("## The runs")[0]
    assert "recommendations re-evaluated (gaitopt reevaluate --group fair)" in section
    assert "fair-pgrl: no run (gaitopt experiment fair)" in section
    config = str(tmp_path / "fair.toml")
    assert main(["reevaluate", "--db", str(db), "--group", config, "--quiet"]) == 0
    section = findings_of(db, capsys).split(f"## {fair.HEADING}")[1].split("## The runs")[0]
    registered, *others = section.split("Gait chosen by ")
    [f4] = [line for line in registered.splitlines() if line.startswith("| F4 |")]
    assert "fair-pso1: " in f4 and "2 ep." in f4
    assert "the protocol's K best (mean)" in section  # the readings beside the test
    assert "Overall: **no verdict yet**." in section  # four of the six have no run
    # race-cma's own output is its recommendation, so the own reading waits for PSO's
    [own] = [o for o in others if o.startswith("its own rule")]
    [f4] = [line for line in own.splitlines() if line.startswith("| F4 |")]
    assert "fair-pso1: 0/2 gaits by its own rule re-evaluated" in f4
    assert "--kind own" in f4
    kinds = ["--kind", "own", "common"]
    assert main(["reevaluate", "--db", str(db), "--group", config, *kinds, "--quiet"]) == 0
    section = findings_of(db, capsys).split(f"## {fair.HEADING}")[1].split("## The runs")[0]
    _, *others = section.split("Gait chosen by ")
    assert [o.split(":")[0] for o in others] == ["its own rule", "the common rule"]
    for reading in others:
        [f4] = [line for line in reading.splitlines() if line.startswith("| F4 |")]
        assert "fair-pso1: " in f4 and "2 ep." in f4 and "re-evaluated" not in f4
    rows = [line for line in section.splitlines() if line.startswith("| 200 | fair-pso1 |")]
    assert any("its own rule" in r for r in rows) and any("the common rule" in r for r in rows)
