"""race-cma2 on the gait (group successor): its pre-registered test and its group."""

from __future__ import annotations

from gaitopt.experiments import config as cfg
from gaitopt.report import fair, stats, successor, team
from tests.report.helpers import HIGH, LOW, MIXED
from tests.report.helpers import episode_entry as entry


def finished():
    names = (successor.OWN, fair.OWN, *(n for _, n in fair.OTHERS))
    return {name: (10, 10) for name in names}


def test_ahead_of_race_cma_and_the_paper_methods_leads_with_holm_over_seven():
    entries = [
        entry(successor.OWN, HIGH, successor.GROUP),
        entry(fair.OWN, LOW, fair.GROUP),
        *(entry(name, LOW, fair.GROUP) for _, name in fair.OTHERS),
    ]
    rows = successor.pairs(entries, finished())
    assert [r.key for r in rows] == [f"S{i}" for i in range(1, 8)]
    assert [r.reading for r in rows] == ["race-cma2 ahead"] * 7
    raw = stats.mann_whitney_u(HIGH, LOW, exact=True).p_value
    assert rows[-1].test.p_holm == min(1.0, 7 * raw)  # ties: every raw p the same
    assert successor.overall(rows) == "race-cma2 leads"


def test_level_with_race_cma_is_said_apart_and_one_paper_method_ahead_puts_it_behind():
    entries = [
        entry(successor.OWN, MIXED, successor.GROUP),
        entry(fair.OWN, HIGH, fair.GROUP),
        entry("fair-pgrl", tuple(v + 0.4 for v in HIGH), fair.GROUP),
        *(entry(name, LOW, fair.GROUP) for _, name in fair.OTHERS[1:]),
    ]
    rows = successor.pairs(entries, finished())
    s1 = rows[0]
    assert s1.other == fair.OWN and s1.reading == "level"
    assert rows[1].reading == "race-cma2 behind"
    assert successor.overall(rows) == "race-cma2 behind"
    text = successor.section(entries, finished())
    assert "Against race-cma (S1): **level**." in text
    assert "Against the paper methods (S2 to S7): **race-cma2 behind**." in text
    assert "| S1 | successor-race-cma2: " in text and "p (Holm over seven)" in text


def test_without_the_fair_group_there_is_no_verdict_and_it_says_what_to_run():
    entries = [entry(successor.OWN, HIGH, successor.GROUP)]
    rows = successor.pairs(entries, {successor.OWN: (10, 10)})
    assert {r.reading for r in rows} == {"no verdict yet"}
    assert "fair-race-cma: no run (gaitopt experiment fair)" in rows[0].note
    assert successor.overall(rows) == "no verdict yet"
    waiting = successor.pairs(entries, {successor.OWN: (10, 10), fair.OWN: (4, 10)})
    assert "fair-race-cma: 4/10 episodes" in waiting[0].note


def test_the_group_runs_race_cma2_under_the_fair_groups_conditions():
    groups = cfg.builtin_groups()
    [run] = groups[successor.GROUP].configurations
    fair_race_cma = next(c for c in groups[fair.GROUP].configurations if c.name == fair.OWN)
    assert run.name == successor.OWN
    assert run.optimizer.method == "race-cma" and run.optimizer.preset == "race-cma2"
    for field in ("parameter_set", "start", "trial", "protocol", "budget_trials"):
        assert getattr(run, field) == getattr(fair_race_cma, field), field


def test_findings_prints_the_section_from_both_groups(tmp_path, capsys):
    from tests.report.helpers import findings_of, one_run_group, reevaluate, run_group

    own = '{ method = "race-cma", preset = "race-cma2" }'
    db = run_group(tmp_path, successor.GROUP, one_run_group("s", successor.OWN, own))
    section = findings_of(db, capsys).split(f"## {successor.HEADING}")[1]
    assert "Against the paper methods (S2 to S7): **no verdict yet**." in section
    assert "fair-race-cma: no run (gaitopt experiment fair)" in section
    race_cma = '{ method = "race-cma" }'
    run_group(tmp_path, fair.GROUP, one_run_group("f", fair.OWN, race_cma), db=db)
    reevaluate(tmp_path, db, successor.GROUP, fair.GROUP)
    section = findings_of(db, capsys).split(f"## {successor.HEADING}")[1].split("\n## ")[0]
    [s1] = [line for line in section.splitlines() if line.startswith("| S1 |")]
    assert "successor-race-cma2: " in s1 and "fair-race-cma: " in s1 and "2 ep." in s1
    assert "no verdict yet" not in s1


def test_at_1000_it_is_read_against_the_team_tables_ten_with_holm_over_ten():
    q = successor.AT_1000
    entries = [
        team.TeamEntry(q.own, "recommended", 1000, HIGH, group=q.group, falls=0, reevals=100),
        *(
            team.TeamEntry(name, "recommended", 1000, LOW, group=group, falls=0, reevals=100)
            for _, group, name in q.others
        ),
        # a reading at another budget is not this question's
        team.TeamEntry("race-cma", "recommended", 200, HIGH, group="peers", falls=0, reevals=100),
    ]
    episodes = {name: (10, 10) for name in (q.own, *(n for _, _, n in q.others))}
    rows = successor.pairs(entries, episodes, q)
    assert [r.key for r in rows] == [f"T{i}" for i in range(1, 11)]
    assert {r.reading for r in rows} == {"race-cma2 ahead"}
    raw = stats.mann_whitney_u(HIGH, LOW, exact=True).p_value
    assert rows[0].test.p_holm == min(1.0, 10 * raw)
    assert successor.overall(rows, q) == "race-cma2 leads"
    text = successor.section(entries, episodes)
    assert "### At 1000 trials (group successor-1000)" in text
    assert "### At 200 trials" not in text  # no run of the 200-trial group
    assert "Against race-cma (T1): **race-cma2 ahead**." in text
    assert "p (Holm over ten)" in text
