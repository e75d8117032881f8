"""race-cma5 on the gait (group successor-wide): its pre-registered test."""

from __future__ import annotations

from gaitopt.report import lookahead, stats, wide
from tests.report.helpers import HIGH, LOW, MIXED, thirty, twenty
from tests.report.helpers import episode_entry as entry


def finished():
    return {
        wide.OWN: (20, 20),
        lookahead.CONFIRM_OTHER: (30, 30),
        lookahead.CONFIRM_OWN: (30, 30),
    }


def _entries(own, race_cma2, race_cma4):
    return [
        entry(wide.OWN, twenty(own), wide.GROUP),
        entry(lookahead.CONFIRM_OTHER, thirty(race_cma2), lookahead.CONFIRM_GROUP),
        entry(lookahead.CONFIRM_OWN, thirty(race_cma4), lookahead.CONFIRM_GROUP),
    ]


def test_race_cma5_is_read_against_confirm_lookaheads_two_presets_with_holm_over_two():
    entries = _entries(HIGH, MIXED, LOW)
    rows = wide.pairs(entries, finished())
    assert [(r.key, r.other) for r in rows] == [
        ("W1", lookahead.CONFIRM_OTHER),
        ("W2", lookahead.CONFIRM_OWN),
    ]
    assert rows[1].reading == "race-cma5 ahead"
    raw = stats.mann_whitney_u(twenty(HIGH), thirty(LOW), exact=True).p_value
    assert rows[1].test.p_holm == min(1.0, 2 * raw)  # the smaller p of two, times two
    text = wide.section(entries, finished())
    assert f"## {wide.HEADING}" in text and "p (Holm over two)" in text
    assert f"**{wide.verdict(rows)}**." in text and "### On episodes of their own" not in text


def test_the_verdict_follows_w1_and_waits_for_every_run():
    rows = wide.pairs(_entries(HIGH, LOW, HIGH), finished())
    assert wide.verdict(rows) == (
        "race-cma5 gives a better gait than race-cma2's; level with race-cma4"
    )
    behind = wide.pairs(_entries(LOW, HIGH, HIGH), finished())
    assert wide.verdict(behind) == "race-cma2's gait is better than race-cma5's; behind race-cma4"
    unfinished = wide.pairs(_entries(HIGH, LOW, HIGH), {**finished(), wide.OWN: (12, 20)})
    assert wide.verdict(unfinished).startswith("no verdict yet")
    assert wide.section(_entries(HIGH, LOW, HIGH), {}) == f"## {wide.HEADING}"


def test_findings_prints_the_section(tmp_path, capsys):
    from tests.report.helpers import findings_of, one_run_group, reevaluate, run_group

    own = '{ method = "race-cma", preset = "race-cma5" }'
    db = run_group(tmp_path, wide.GROUP, one_run_group("w", wide.OWN, own))
    section = findings_of(db, capsys).split(f"## {wide.HEADING}")[1]
    assert "**no verdict yet" in section
    other = '{ method = "race-cma", preset = "race-cma2" }'
    run_group(
        tmp_path,
        lookahead.CONFIRM_GROUP,
        one_run_group("c", lookahead.CONFIRM_OTHER, other),
        db=db,
    )
    reevaluate(tmp_path, db, wide.GROUP, lookahead.CONFIRM_GROUP)
    section = findings_of(db, capsys).split(f"## {wide.HEADING}")[1].split("\n## ")[0]
    [w1] = [line for line in section.splitlines() if line.startswith("| W1 |")]
    assert "wide-race-cma5: " in w1 and "confirm-lookahead-race-cma2-200: " in w1
    assert "2 ep." in w1 and "no verdict yet" not in w1
