"""race-cma3 on the gait (group successor-mirrored): its pre-registered test."""

from __future__ import annotations

from dataclasses import replace

from gaitopt.experiments import config as cfg
from gaitopt.optim.race_cma import PRESETS
from gaitopt.report import fair, mirrored, stats, successor
from tests.report.helpers import HIGH, LOW, MIXED, twenty
from tests.report.helpers import episode_entry as entry


def finished():
    return {name: (10, 10) for name in (mirrored.OWN, successor.OWN, fair.OWN)}


def test_race_cma3_is_read_against_race_cma2_and_race_cma_with_holm_over_two():
    entries = [
        entry(mirrored.OWN, HIGH, mirrored.GROUP),
        entry(successor.OWN, MIXED, successor.GROUP),
        entry(fair.OWN, LOW, fair.GROUP),
    ]
    rows = mirrored.pairs(entries, finished())
    assert [(r.key, r.other, r.reading) for r in rows] == [
        ("M1", successor.OWN, "level"),
        ("M2", fair.OWN, "race-cma3 ahead"),
    ]
    raw = stats.mann_whitney_u(HIGH, LOW, exact=True).p_value
    assert rows[1].test.p_holm == min(1.0, 2 * raw)  # the smaller p of two, times two
    assert mirrored.verdict(rows) == "not shown to differ from race-cma2's gait; ahead of race-cma"
    text = mirrored.section(entries, finished())
    assert f"## {mirrored.HEADING}" in text and "p (Holm over two)" in text
    assert f"**{mirrored.verdict(rows)}**." in text


def test_the_verdict_follows_m1_and_waits_for_every_run():
    ahead = [
        entry(mirrored.OWN, HIGH, mirrored.GROUP),
        entry(successor.OWN, LOW, successor.GROUP),
        entry(fair.OWN, MIXED, fair.GROUP),
    ]
    rows = mirrored.pairs(ahead, finished())
    assert mirrored.verdict(rows) == (
        "the mirrored candidates give a better gait than race-cma2's; level with race-cma"
    )
    behind = [entry(mirrored.OWN, LOW, mirrored.GROUP), *ahead[1:]]
    behind[1] = entry(successor.OWN, HIGH, successor.GROUP)
    rows = mirrored.pairs(behind, finished())
    assert mirrored.verdict(rows) == "race-cma2's gait is better than race-cma3's; behind race-cma"
    assert mirrored.verdict(mirrored.pairs(ahead[:2], finished())).startswith("no verdict yet")
    unfinished = mirrored.pairs(ahead, {**finished(), mirrored.OWN: (6, 10)})
    assert mirrored.verdict(unfinished).startswith("no verdict yet")


def test_the_group_is_race_cma3_under_the_successor_groups_conditions():
    groups = cfg.builtin_groups()
    [run] = groups[mirrored.GROUP].configurations
    [own] = groups[successor.GROUP].configurations
    assert run.name == mirrored.OWN
    assert (run.optimizer.method, run.optimizer.preset) == ("race-cma", "race-cma3")
    assert not run.optimizer.settings
    assert replace(PRESETS["race-cma3"], mirrored=False) == PRESETS[own.optimizer.preset]
    for field in ("parameter_set", "start", "trial", "protocol", "budget_trials"):
        assert getattr(run, field) == getattr(own, field), field


def test_findings_prints_the_section(tmp_path, capsys):
    from tests.report.helpers import findings_of, one_run_group, reevaluate, run_group

    own = '{ method = "race-cma", preset = "race-cma3" }'
    db = run_group(tmp_path, mirrored.GROUP, one_run_group("m", mirrored.OWN, own))
    section = findings_of(db, capsys).split(f"## {mirrored.HEADING}")[1]
    assert "**no verdict yet" in section
    other = '{ method = "race-cma", preset = "race-cma2" }'
    run_group(tmp_path, successor.GROUP, one_run_group("s", successor.OWN, other), db=db)
    reevaluate(tmp_path, db, mirrored.GROUP, successor.GROUP)
    section = findings_of(db, capsys).split(f"## {mirrored.HEADING}")[1].split("\n## ")[0]
    [m1] = [line for line in section.splitlines() if line.startswith("| M1 |")]
    assert "successor-race-cma3: " in m1 and "successor-race-cma2: " in m1 and "2 ep." in m1
    assert "no verdict yet" not in m1


def confirm_finished():
    return {mirrored.CONFIRM_OWN: (20, 20), mirrored.CONFIRM_OTHER: (20, 20)}


def test_the_confirm_group_reads_race_cma3_against_race_cma2_with_one_test():
    entries = [
        entry(mirrored.CONFIRM_OWN, twenty(LOW), mirrored.CONFIRM_GROUP),
        entry(mirrored.CONFIRM_OTHER, twenty(HIGH), mirrored.CONFIRM_GROUP),
    ]
    [row] = mirrored.confirm_pairs(entries, confirm_finished())
    assert (row.key, row.other, row.reading) == ("C1", mirrored.CONFIRM_OTHER, "race-cma3 behind")
    raw = stats.mann_whitney_u(twenty(LOW), twenty(HIGH), exact=True).p_value
    assert row.test.p_holm == raw  # one test: nothing to adjust
    assert mirrored.confirm_verdict([row]).startswith("the mirrored candidates cost on the gait")
    level = [entries[0], entry(mirrored.CONFIRM_OTHER, twenty(LOW), mirrored.CONFIRM_GROUP)]
    assert mirrored.confirm_verdict(mirrored.confirm_pairs(level, confirm_finished())) == (
        "no difference found between race-cma3's and race-cma2's gaits"
    )
    waiting = mirrored.confirm_pairs(entries, {**confirm_finished(), mirrored.CONFIRM_OWN: (9, 20)})
    assert mirrored.confirm_verdict(waiting).startswith("no verdict yet")
    # the page: the confirm group's part alone when only its runs are stored
    text = mirrored.section(entries, confirm_finished())
    assert f"### On episodes of their own (group {mirrored.CONFIRM_GROUP})" in text
    assert "p (one test: not adjusted)" in text and "Holm over one" not in text
    assert "| M1 |" not in text and "| C1 |" in text
    both = mirrored.section(entries, {**confirm_finished(), **finished()})
    assert both.index("| M1 |") < both.index("| C1 |")


def test_the_confirm_group_runs_both_presets_under_the_successor_conditions():
    groups = cfg.builtin_groups()
    runs = {c.name: c for c in groups[mirrored.CONFIRM_GROUP].configurations}
    [own] = groups[successor.GROUP].configurations
    assert list(runs) == [mirrored.CONFIRM_OWN, mirrored.CONFIRM_OTHER]
    assert runs[mirrored.CONFIRM_OWN].optimizer.preset == "race-cma3"
    assert runs[mirrored.CONFIRM_OTHER].optimizer.preset == own.optimizer.preset == "race-cma2"
    for run in runs.values():
        assert run.optimizer.method == "race-cma" and not run.optimizer.settings
        assert run.protocol.episodes == 20
        assert replace(run.protocol, episodes=own.protocol.episodes) == own.protocol
        for field in ("parameter_set", "start", "trial", "budget_trials"):
            assert getattr(run, field) == getattr(own, field), field
