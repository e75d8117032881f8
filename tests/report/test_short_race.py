"""race-cma7 on the gait (group successor-short-race): its pre-registered test."""

from __future__ import annotations

from gaitopt.report import lookahead, short_race, stats, wide
from tests.report.helpers import HIGH, LOW, MIXED, thirty, twenty
from tests.report.helpers import episode_entry as entry


def finished():
    return {
        short_race.OWN: (20, 20),
        lookahead.CONFIRM_OTHER: (30, 30),
        wide.OWN: (20, 20),
    }


def _entries(own, race_cma2, race_cma5):
    return [
        entry(short_race.OWN, twenty(own), short_race.GROUP),
        entry(lookahead.CONFIRM_OTHER, thirty(race_cma2), lookahead.CONFIRM_GROUP),
        entry(wide.OWN, twenty(race_cma5), wide.GROUP),
        # confirm-lookahead's race-cma4 is not read
        entry(lookahead.CONFIRM_OWN, thirty(HIGH), lookahead.CONFIRM_GROUP),
    ]


def test_race_cma7_is_read_against_race_cma2_and_race_cma5_with_holm_over_two():
    entries = _entries(HIGH, MIXED, LOW)
    rows = short_race.pairs(entries, finished())
    assert [(r.key, r.other) for r in rows] == [
        ("R1", lookahead.CONFIRM_OTHER),
        ("R2", wide.OWN),
    ]
    assert rows[1].reading == "race-cma7 ahead"
    raw = stats.mann_whitney_u(twenty(HIGH), twenty(LOW), exact=True).p_value
    assert rows[1].test.p_holm == min(1.0, 2 * raw)  # the smaller p of two, times two
    text = short_race.section(entries, finished())
    assert f"## {short_race.HEADING}" in text and "p (Holm over two)" in text
    assert f"**{short_race.verdict(rows)}**." in text


def test_the_verdict_follows_r1_and_waits_for_every_run():
    rows = short_race.pairs(_entries(HIGH, LOW, HIGH), finished())
    assert short_race.verdict(rows) == (
        "race-cma7 gives a better gait than race-cma2's; level with race-cma5"
    )
    behind = short_race.pairs(_entries(LOW, HIGH, HIGH), finished())
    assert short_race.verdict(behind) == (
        "race-cma2's gait is better than race-cma7's; behind race-cma5"
    )
    unfinished = short_race.pairs(_entries(HIGH, LOW, HIGH), {**finished(), wide.OWN: (12, 20)})
    assert short_race.verdict(unfinished).startswith("no verdict yet")
    assert short_race.section(_entries(HIGH, LOW, HIGH), {}) == f"## {short_race.HEADING}"


def test_findings_prints_the_section(tmp_path, capsys):
    from tests.report.helpers import findings_of, one_run_group, reevaluate, run_group

    own = '{ method = "race-cma", preset = "race-cma7" }'
    db = run_group(tmp_path, short_race.GROUP, one_run_group("s", short_race.OWN, own))
    section = findings_of(db, capsys).split(f"## {short_race.HEADING}")[1]
    assert "**no verdict yet" in section
    other = '{ method = "race-cma", preset = "race-cma2" }'
    run_group(
        tmp_path,
        lookahead.CONFIRM_GROUP,
        one_run_group("c", lookahead.CONFIRM_OTHER, other),
        db=db,
    )
    five = '{ method = "race-cma", preset = "race-cma5" }'
    run_group(tmp_path, wide.GROUP, one_run_group("w", wide.OWN, five), db=db)
    reevaluate(tmp_path, db, short_race.GROUP, lookahead.CONFIRM_GROUP, wide.GROUP)
    section = findings_of(db, capsys).split(f"## {short_race.HEADING}")[1].split("\n## ")[0]
    [r1] = [line for line in section.splitlines() if line.startswith("| R1 |")]
    assert "short-race-cma7: " in r1 and "confirm-lookahead-race-cma2-200: " in r1
    assert "2 ep." in r1 and "no verdict yet" not in r1
    [r2] = [line for line in section.splitlines() if line.startswith("| R2 |")]
    assert "wide-race-cma5: " in r2 and "2 ep." in r2
    assert "**no verdict yet" not in section
