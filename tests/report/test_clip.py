"""race-cma6 on the gait at 1000 trials (group successor-clip): its pre-registered test."""

from __future__ import annotations

from gaitopt.report import clip, stats, successor, team
from tests.report.helpers import HIGH, LOW, MIXED, twenty

RACE_CMA2 = successor.AT_1000.own


def finished():
    return {clip.OWN: (20, 20), RACE_CMA2: (10, 10), "cmaes": (10, 10)}


def _entry(run, values, group, trials=1000):
    return team.TeamEntry(run, "recommended", trials, values, group=group, falls=1, reevals=100)


def _entries(own, race_cma2, cmaes):
    return [
        _entry(clip.OWN, twenty(own), clip.GROUP),
        _entry(RACE_CMA2, race_cma2, successor.AT_1000.group),
        _entry("cmaes", cmaes, "peers"),
        # the peers' runs at 200 trials are not read
        _entry("cmaes", tuple(v + 1.0 for v in HIGH), "peers", trials=200),
    ]


def test_race_cma6_is_read_at_1000_trials_against_race_cma2_and_cmaes_with_holm_over_two():
    entries = _entries(HIGH, MIXED, LOW)
    rows = clip.pairs(entries, finished())
    assert [(r.key, r.other) for r in rows] == [("C1", RACE_CMA2), ("C2", "cmaes")]
    assert rows[1].reading == "race-cma6 ahead"
    raw = stats.mann_whitney_u(twenty(HIGH), LOW, exact=True).p_value
    assert rows[1].test.p_holm == min(1.0, 2 * raw)  # the smaller p of two, times two
    text = clip.section(entries, finished())
    assert f"## {clip.HEADING}" in text and "p (Holm over two)" in text
    assert f"**{clip.verdict(rows)}**." in text and "### On episodes of their own" not in text


def test_the_verdict_follows_c1_and_waits_for_every_run():
    rows = clip.pairs(_entries(HIGH, LOW, HIGH), finished())
    assert clip.verdict(rows) == (
        "race-cma6 gives a better gait at 1000 trials than race-cma2's; level with CMA-ES"
    )
    behind = clip.pairs(_entries(LOW, HIGH, HIGH), finished())
    assert clip.verdict(behind) == (
        "race-cma2's gait at 1000 trials is better than race-cma6's; behind CMA-ES"
    )
    unfinished = clip.pairs(_entries(HIGH, LOW, HIGH), {**finished(), clip.OWN: (12, 20)})
    assert clip.verdict(unfinished).startswith("no verdict yet")
    assert clip.section(_entries(HIGH, LOW, HIGH), {}) == f"## {clip.HEADING}"


def _at_1000(description: str, name: str, preset: str) -> str:
    from tests.report.helpers import one_run_group

    optimizer = f'{{ method = "race-cma", preset = "{preset}" }}'
    toml = one_run_group(description, name, optimizer)
    assert "budget_trials = 200" in toml
    return toml.replace("budget_trials = 200", "budget_trials = 1000")


def test_findings_prints_the_section(tmp_path, capsys):
    from tests.report.helpers import findings_of, reevaluate, run_group

    db = run_group(tmp_path, clip.GROUP, _at_1000("c", clip.OWN, "race-cma6"))
    section = findings_of(db, capsys).split(f"## {clip.HEADING}")[1]
    assert "**no verdict yet" in section
    group = successor.AT_1000.group
    run_group(tmp_path, group, _at_1000("s", RACE_CMA2, "race-cma2"), db=db)
    cmaes = _at_1000("p", "cmaes", "race-cma").replace(
        '{ method = "race-cma", preset = "race-cma" }', '{ method = "cmaes" }'
    )
    run_group(tmp_path, "peers", cmaes, db=db)
    reevaluate(tmp_path, db, clip.GROUP, group, "peers")
    section = findings_of(db, capsys).split(f"## {clip.HEADING}")[1].split("\n## ")[0]
    [c1] = [line for line in section.splitlines() if line.startswith("| C1 |")]
    assert f"{clip.OWN}: " in c1 and f"{RACE_CMA2}: " in c1
    assert "2 ep." in c1 and "no verdict yet" not in c1
    # CMA-ES is read from the team table's runs (the peers group at its budget)
    [c2] = [line for line in section.splitlines() if line.startswith("| C2 |")]
    assert "cmaes: " in c2 and "2 ep." in c2 and "no verdict yet" not in c2
    assert "**no verdict yet" not in section
