"""race-cma2 with one change taken out (group successor-ablation): its pre-registered test."""

from __future__ import annotations

from gaitopt.experiments import config as cfg
from gaitopt.optim.race_cma import PRESETS, RaceCMASettings
from gaitopt.report import ablation, fair, stats, successor
from tests.report.helpers import HIGH, LOW, MIXED
from tests.report.helpers import episode_entry as entry


def finished():
    return {name: (10, 10) for name in (successor.OWN, *(n for _, n, _ in ablation.VARIANTS))}


def test_a_variant_behind_race_cma2_shows_its_missing_change_matters_holm_over_three():
    entries = [
        entry(successor.OWN, HIGH, successor.GROUP),
        entry("ablation-no-first-step", LOW, ablation.GROUP),
        entry("ablation-no-mean-rate", MIXED, ablation.GROUP),
        entry("ablation-no-radial", tuple(v + 0.4 for v in HIGH), ablation.GROUP),
    ]
    rows = ablation.pairs(entries, finished())
    assert [r.key for r in rows] == ["A1", "A2", "A3"]
    assert [r.reading for r in rows] == ["race-cma2 ahead", "level", "race-cma2 behind"]
    raw = stats.mann_whitney_u(HIGH, LOW, exact=True).p_value
    assert rows[0].test.p_holm == min(1.0, 3 * raw)  # A1 and A3 tie for the smallest p
    said = ablation.mattering(rows)
    assert said == (
        "shown to matter: the first step 0.2 / sqrt(N); "
        "the gait is better without: the fall model's radial term"
    )
    text = ablation.section(entries, finished())
    assert f"## {ablation.HEADING}" in text and "p (Holm over three)" in text
    assert f"**{said}**." in text


def test_all_level_says_no_change_shown_and_a_missing_run_gives_no_verdict():
    entries = [
        entry(successor.OWN, MIXED, successor.GROUP),
        *(entry(name, HIGH, ablation.GROUP) for _, name, _ in ablation.VARIANTS),
    ]
    rows = ablation.pairs(entries, finished())
    assert {r.reading for r in rows} == {"level"}
    assert ablation.mattering(rows) == "no change shown to matter on its own"
    waiting = ablation.pairs(entries[:-1], finished())
    assert ablation.mattering(waiting).startswith("no verdict yet")
    # every test computable, but one variant's run has not finished its episodes
    unfinished = ablation.pairs(entries, {**finished(), "ablation-no-radial": (4, 10)})
    assert unfinished[-1].test is not None
    assert ablation.mattering(unfinished).startswith("no verdict yet")


def test_each_variant_is_race_cma2_with_exactly_one_change_taken_out():
    groups = cfg.builtin_groups()
    runs = {c.name: c for c in groups[ablation.GROUP].configurations}
    [own] = groups[successor.GROUP].configurations
    assert list(runs) == [name for _, name, _ in ablation.VARIANTS]
    full = PRESETS["race-cma2"]
    base = RaceCMASettings()
    changes = {"first_step", "mean_rate", "fall_model_radial"}
    assert {k for k in changes if getattr(full, k) != getattr(base, k)} == changes
    for (_, name, _), taken_out in zip(
        ablation.VARIANTS, ("first_step", "mean_rate", "fall_model_radial"), strict=True
    ):
        run = runs[name]
        assert run.optimizer.method == "race-cma" and run.optimizer.preset is None
        settings = RaceCMASettings(**dict(run.optimizer.settings))
        differs = {k for k in changes if getattr(settings, k) != getattr(full, k)}
        assert differs == {taken_out}, name
        assert getattr(settings, taken_out) == getattr(base, taken_out)
        for field in ("parameter_set", "start", "trial", "protocol", "budget_trials"):
            assert getattr(run, field) == getattr(own, field), (name, field)


def test_findings_prints_the_section(tmp_path, capsys):
    from tests.report.helpers import findings_of, one_run_group, reevaluate, run_group

    variant = '{ method = "race-cma", settings = { first_step = 0.2, mean_rate = 0.7 } }'
    db = run_group(tmp_path, ablation.GROUP, one_run_group("a", "ablation-no-radial", variant))
    section = findings_of(db, capsys).split(f"## {ablation.HEADING}")[1]
    assert "**no verdict yet" in section
    own = '{ method = "race-cma", preset = "race-cma2" }'
    run_group(tmp_path, successor.GROUP, one_run_group("s", successor.OWN, own), db=db)
    reevaluate(tmp_path, db, ablation.GROUP, successor.GROUP)
    section = findings_of(db, capsys).split(f"## {ablation.HEADING}")[1].split("\n## ")[0]
    [a3] = [line for line in section.splitlines() if line.startswith("| A3 |")]
    assert "successor-race-cma2: " in a3 and "ablation-no-radial: " in a3 and "2 ep." in a3
    assert "no verdict yet" not in a3


def test_the_first_step_alone_is_read_against_race_cma2_and_race_cma_with_holm_over_two():
    episodes = {name: (10, 10) for name in (ablation.FIRST_STEP, successor.OWN, fair.OWN)}
    entries = [
        entry(ablation.FIRST_STEP, MIXED, ablation.FIRST_STEP_GROUP),
        entry(successor.OWN, HIGH, successor.GROUP),
        entry(fair.OWN, LOW, fair.GROUP),
    ]
    rows = ablation.first_step_pairs(entries, episodes)
    assert [(r.key, r.other, r.reading) for r in rows] == [
        ("F1", successor.OWN, "level"),
        ("F2", fair.OWN, "the first step alone ahead"),
    ]
    raw = stats.mann_whitney_u(MIXED, LOW, exact=True).p_value
    assert rows[1].test.p_holm == min(1.0, 2 * raw)  # the smaller p of two, times two
    assert ablation.first_step_verdict(rows).startswith("the first step alone gives race-cma2's")
    behind = [entry(ablation.FIRST_STEP, LOW, ablation.FIRST_STEP_GROUP), *entries[1:]]
    rows = ablation.first_step_pairs(behind, episodes)
    assert ablation.first_step_verdict(rows) == (
        "not shown to give race-cma2's gait: behind race-cma2, level with race-cma"
    )
    text = ablation.section(entries, {**episodes, **finished()})
    assert f"### The first step alone (group {ablation.FIRST_STEP_GROUP})" in text
    assert "p (Holm over two)" in text
    assert "### The first step alone" not in ablation.section(entries, finished())
    waiting = ablation.first_step_pairs(entries[:2], episodes)
    assert ablation.first_step_verdict(waiting).startswith("no verdict yet")
    unfinished = ablation.first_step_pairs(entries, {**episodes, ablation.FIRST_STEP: (6, 10)})
    assert ablation.first_step_verdict(unfinished).startswith("no verdict yet")


def test_the_first_step_group_is_race_cma_with_race_cma2s_first_step_only():
    groups = cfg.builtin_groups()
    [run] = groups[ablation.FIRST_STEP_GROUP].configurations
    [own] = groups[successor.GROUP].configurations
    assert run.name == ablation.FIRST_STEP and run.optimizer.preset is None
    settings = RaceCMASettings(**dict(run.optimizer.settings))
    assert settings == RaceCMASettings(first_step=PRESETS["race-cma2"].first_step)
    for field in ("parameter_set", "start", "trial", "protocol", "budget_trials"):
        assert getattr(run, field) == getattr(own, field), field
