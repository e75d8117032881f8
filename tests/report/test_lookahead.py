"""race-cma4 on the gait (group successor-lookahead): its pre-registered test."""

from __future__ import annotations

from dataclasses import replace

from gaitopt.experiments import config as cfg
from gaitopt.optim.race_cma import PRESETS
from gaitopt.report import lookahead, mirrored, stats
from tests.report.helpers import HIGH, LOW, MIXED, thirty, twenty
from tests.report.helpers import episode_entry as entry


def finished():
    return {
        name: (20, 20) for name in (lookahead.OWN, mirrored.CONFIRM_OTHER, mirrored.CONFIRM_OWN)
    }


def test_race_cma4_is_read_against_race_cma2_and_race_cma3_with_holm_over_two():
    entries = [
        entry(lookahead.OWN, twenty(HIGH), lookahead.GROUP),
        entry(mirrored.CONFIRM_OTHER, twenty(MIXED), mirrored.CONFIRM_GROUP),
        entry(mirrored.CONFIRM_OWN, twenty(LOW), mirrored.CONFIRM_GROUP),
    ]
    rows = lookahead.pairs(entries, finished())
    assert [(r.key, r.other) for r in rows] == [
        ("L1", mirrored.CONFIRM_OTHER),
        ("L2", mirrored.CONFIRM_OWN),
    ]
    assert rows[1].reading == "race-cma4 ahead"
    raw = stats.mann_whitney_u(twenty(HIGH), twenty(LOW), exact=True).p_value
    assert rows[1].test.p_holm == min(1.0, 2 * raw)  # the smaller p of two, times two
    text = lookahead.section(entries, finished())
    assert f"## {lookahead.HEADING}" in text and "p (Holm over two)" in text
    assert f"**{lookahead.verdict(rows)}**." in text


def test_the_verdict_follows_l1_and_waits_for_every_run():
    ahead = [
        entry(lookahead.OWN, twenty(HIGH), lookahead.GROUP),
        entry(mirrored.CONFIRM_OTHER, twenty(LOW), mirrored.CONFIRM_GROUP),
        entry(mirrored.CONFIRM_OWN, twenty(HIGH), mirrored.CONFIRM_GROUP),
    ]
    rows = lookahead.pairs(ahead, finished())
    assert lookahead.verdict(rows) == (
        "race-cma4 gives a better gait than race-cma2's; level with race-cma3"
    )
    behind = [
        entry(lookahead.OWN, twenty(LOW), lookahead.GROUP),
        entry(mirrored.CONFIRM_OTHER, twenty(HIGH), mirrored.CONFIRM_GROUP),
        entry(mirrored.CONFIRM_OWN, twenty(HIGH), mirrored.CONFIRM_GROUP),
    ]
    assert lookahead.verdict(lookahead.pairs(behind, finished())) == (
        "race-cma2's gait is better than race-cma4's; behind race-cma3"
    )
    unfinished = lookahead.pairs(ahead, {**finished(), lookahead.OWN: (12, 20)})
    assert lookahead.verdict(unfinished).startswith("no verdict yet")
    assert lookahead.verdict(lookahead.pairs(ahead[:2], finished())).startswith("no verdict yet")


def test_the_group_is_race_cma4_under_the_confirm_mirrored_conditions():
    groups = cfg.builtin_groups()
    [run] = groups[lookahead.GROUP].configurations
    others = {c.name: c for c in groups[mirrored.CONFIRM_GROUP].configurations}
    assert run.name == lookahead.OWN
    assert (run.optimizer.method, run.optimizer.preset) == ("race-cma", "race-cma4")
    assert not run.optimizer.settings
    assert replace(PRESETS["race-cma4"], fall_lookahead=1.0) == PRESETS["race-cma3"]
    for other in others.values():
        for field in ("parameter_set", "start", "trial", "protocol", "budget_trials"):
            assert getattr(run, field) == getattr(other, field), field


def test_findings_prints_the_section(tmp_path, capsys):
    from tests.report.helpers import findings_of, one_run_group, reevaluate, run_group

    own = '{ method = "race-cma", preset = "race-cma4" }'
    db = run_group(tmp_path, lookahead.GROUP, one_run_group("l", lookahead.OWN, own))
    section = findings_of(db, capsys).split(f"## {lookahead.HEADING}")[1]
    assert "**no verdict yet" in section
    other = '{ method = "race-cma", preset = "race-cma2" }'
    run_group(
        tmp_path, mirrored.CONFIRM_GROUP, one_run_group("c", mirrored.CONFIRM_OTHER, other), db=db
    )
    reevaluate(tmp_path, db, lookahead.GROUP, mirrored.CONFIRM_GROUP)
    section = findings_of(db, capsys).split(f"## {lookahead.HEADING}")[1].split("\n## ")[0]
    [l1] = [line for line in section.splitlines() if line.startswith("| L1 |")]
    assert "lookahead-race-cma4: " in l1 and "confirm-race-cma2-200: " in l1 and "2 ep." in l1
    assert "no verdict yet" not in l1


def confirm_finished():
    return {lookahead.CONFIRM_OWN: (30, 30), lookahead.CONFIRM_OTHER: (30, 30)}


def test_the_confirm_group_reads_race_cma4_against_race_cma2_with_one_test():
    entries = [
        entry(lookahead.CONFIRM_OWN, thirty(HIGH), lookahead.CONFIRM_GROUP),
        entry(lookahead.CONFIRM_OTHER, thirty(LOW), lookahead.CONFIRM_GROUP),
    ]
    [row] = lookahead.confirm_pairs(entries, confirm_finished())
    assert (row.key, row.other, row.reading) == ("K1", lookahead.CONFIRM_OTHER, "race-cma4 ahead")
    raw = stats.mann_whitney_u(thirty(HIGH), thirty(LOW), exact=True).p_value
    assert row.test.p_holm == raw  # one test: nothing to adjust
    assert lookahead.confirm_verdict([row]).startswith("confirmed")
    level = [entries[0], entry(lookahead.CONFIRM_OTHER, thirty(HIGH), lookahead.CONFIRM_GROUP)]
    assert lookahead.confirm_verdict(lookahead.confirm_pairs(level, confirm_finished())) == (
        "race-cma4's lead over race-cma2 is not confirmed"
    )
    waiting = lookahead.confirm_pairs(
        entries, {**confirm_finished(), lookahead.CONFIRM_OWN: (9, 30)}
    )
    assert lookahead.confirm_verdict(waiting).startswith("no verdict yet")
    text = lookahead.section(entries, confirm_finished())
    assert f"### On episodes of their own (group {lookahead.CONFIRM_GROUP})" in text
    assert "p (one test: not adjusted)" in text and "| L1 |" not in text and "| K1 |" in text
    both = lookahead.section(entries, {**confirm_finished(), **finished()})
    assert both.index("| L1 |") < both.index("| K1 |")


def test_the_confirm_group_runs_both_presets_under_the_same_conditions():
    groups = cfg.builtin_groups()
    runs = {c.name: c for c in groups[lookahead.CONFIRM_GROUP].configurations}
    [first] = groups[lookahead.GROUP].configurations
    assert list(runs) == [lookahead.CONFIRM_OWN, lookahead.CONFIRM_OTHER]
    assert runs[lookahead.CONFIRM_OWN].optimizer.preset == "race-cma4"
    assert runs[lookahead.CONFIRM_OTHER].optimizer.preset == "race-cma2"
    for run in runs.values():
        assert run.optimizer.method == "race-cma" and not run.optimizer.settings
        assert run.protocol.episodes == 30
        assert replace(run.protocol, episodes=first.protocol.episodes) == first.protocol
        for field in ("parameter_set", "start", "trial", "budget_trials"):
            assert getattr(run, field) == getattr(first, field), field
