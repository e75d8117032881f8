"""docs/reproduction.md's Sec. IX block comes from the committed stand-in archives."""

from __future__ import annotations

from pathlib import Path

import pytest

from gaitopt.cli import main
from tests.repo_scripts import load_script


def _make():
    return load_script("docs/make_sec9.py")


def _trials(make, rows):
    """rows: (fell, reached, top speed cm/s or None), numbered from 1."""
    return [
        make.Trial(i, 1.2 if reached else 0.1, reached, fell, None if top is None else top / 100)
        for i, (fell, reached, top) in enumerate(rows, start=1)
    ]


def test_trials_to_a_gain_is_the_first_trial_where_the_last_ten_reached_medians_it(monkeypatch):
    make = _make()
    monkeypatch.setattr(make, "WINDOW", 3)
    rows = [
        (False, True, 20.0),
        (True, False, None),  # a fall: not a top speed, but a fall spent
        (False, True, 30.0),
        (False, True, 33.0),  # last three reached: 20, 30, 33 -> median 30
        (False, True, 35.0),  # 30, 33, 35 -> 33
        (True, False, None),
        (False, True, 40.0),  # 33, 35, 40 -> 35
    ]
    trials = _trials(make, rows)
    assert make.trials_to(trials, 0.30) == 4
    assert make.trials_to(trials, 0.31) == 5
    assert make.trials_to(trials, 0.35) == 7
    assert make.trials_to(trials, 0.36) is None
    assert make.falls_until(trials, 5) == 1
    assert make.falls_until(trials, None) == 2


def test_a_gaits_speeds_are_medians_of_its_rewalks_and_a_fall_has_no_top_speed():
    make = _make()
    walks = [
        {"distance_m": 3.0, "time_s": 15.0, "fell": False, "reached": True, "top_speed_mps": 0.3},
        {"distance_m": 3.0, "time_s": 10.0, "fell": False, "reached": True, "top_speed_mps": 0.4},
        {"distance_m": 1.0, "time_s": 10.0, "fell": True, "reached": False, "top_speed_mps": 0.9},
    ]
    s = make.speeds({"walks": walks})
    assert s.top_mps == pytest.approx(0.35)
    assert s.average_mps == pytest.approx(0.2)
    assert (s.falls, s.walks) == (1, 3)


def test_the_block_is_rebuilt_from_a_stand_in_archive_and_checked(tmp_path, monkeypatch):
    make = _make()
    monkeypatch.setattr(make, "REWALK_SEEDS", 2)
    db, data = tmp_path / "sec9.sqlite", tmp_path / "data"
    data.mkdir()
    run = "sec9-race-cma-200-1"
    robot = ["robot", "start", run, "--config", "real-race-cma", "--trials", "3"]
    assert main([*robot, "--d-exp", "0.4", "--db", str(db)]) == 0
    assert main(["robot", "run", run, "--driver", "standin", "--db", str(db), "--quiet"]) == 0
    assert (
        main(["export", "--db", str(db), "--run", run, "--out", str(data / f"{run}.jsonl.xz")]) == 0
    )
    page = tmp_path / "page.md"
    page.write_text("before\n<!-- generated: sec9 -->\nold\n<!-- end: sec9 -->\nafter\n")
    assert make.build(data=data, page_path=page, figure=tmp_path / "fig5.png") == 0
    text = page.read_text()
    assert text.startswith("before\n") and text.endswith("after\n") and "old" not in text
    row = next(line for line in text.splitlines() if line.startswith(f"| {run} |"))
    assert "| 3/3 |" in row
    walks = (data / "rewalks.json").read_text()
    assert walks.count('"seed"') in (2, 4)  # start and end gait, 2 walks each (1 if equal)
    assert (tmp_path / "fig5.png").stat().st_size > 0

    def no_walking(*_args, **_kwargs):
        raise AssertionError("--check walks nothing")

    monkeypatch.setattr(make, "walk_once", no_walking)
    assert make.build(data=data, page_path=page, figure=None, check=True) == 0
    page.write_text(text.replace("| 3/3 |", "| 2/3 |"))
    assert make.build(data=data, page_path=page, figure=None, check=True) == 1


def test_the_reproduction_page_is_current_with_the_committed_stand_in_runs():
    make = _make()
    if not sorted(make.DATA.glob("*.jsonl.xz")):
        pytest.skip("no stand-in run committed")
    assert make.build(figure=None, check=True) == 0, "run python docs/make_sec9.py"


def test_the_page_has_the_block():
    text = Path(_make().PAGE).read_text(encoding="utf-8")
    assert "<!-- generated: sec9 -->" in text and "<!-- end: sec9 -->" in text


def test_the_model_start_gait_is_the_one_its_rule_chooses_from_the_study(tmp_path, capsys):
    """scripts/sec9/*-from-model.toml start from the gait scripts/sec9_start.py chooses
    (the study's race-cma recommendation of highest re-evaluated mean), every digit."""
    import tomllib

    from tests.repo_scripts import ROOT

    start = load_script("scripts/sec9_start.py")
    rows, params = start.choose(ROOT / "docs/data/study/peers.jsonl.xz", "race-cma")
    assert len(rows) == 10 and max(rows, key=lambda r: r[1])[0] == 6  # episode 7
    for name in ("real-from-model.toml", "real-race-cma-from-model.toml"):
        config = tomllib.loads((ROOT / "scripts/sec9" / name).read_text())
        assert config["configuration"][0]["base"] == params, name
    # --like writes a configuration that is the template's but for its name and base
    from gaitopt.experiments import config as cfg

    template = ROOT / "scripts/sec9/real-race-cma-from-model.toml"
    written = tmp_path / "again.toml"
    written.write_text(start.configuration(template, "again", "the race-cma gait", params))
    (a,), (b,) = cfg.load_file(written).configurations, cfg.load_file(template).configurations
    ia, ib = a.identity(), b.identity()
    assert ia.pop("name") == "again" and ia == {k: v for k, v in ib.items() if k != "name"}
    assert start.main([str(tmp_path / "none.jsonl.xz"), "race-cma"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("sec9_start: ") and len(err.strip().splitlines()) == 1


def test_the_start_gait_waits_for_every_episodes_re_evaluation(monkeypatch, capsys):
    """The rule compares every episode of the run: with one episode's re-evaluation
    missing, or one walk of one, sec9_start refuses (one line, exit 2) instead of
    choosing among the episodes it has (sec9.sh then skips the runs from that gait)."""
    from tests.repo_scripts import ROOT

    start = load_script("scripts/sec9_start.py")
    whole = start.reevaluated
    archive = ROOT / "docs/data/study/peers.jsonl.xz"
    no_last_episode, one_walk_short = (
        lambda w: w.episode == 9,
        lambda w: w.episode == 0 and w.repetition == 0,
    )
    monkeypatch.setattr(
        start, "reevaluated", lambda *a: [w for w in whole(*a) if not no_last_episode(w)]
    )
    try:
        start.choose(archive, "race-cma")
    except ValueError as exc:
        assert "9 of 10 episodes" in str(exc)
    else:
        raise AssertionError("a run with an episode not re-evaluated gave a gait")
    monkeypatch.setattr(
        start, "reevaluated", lambda *a: [w for w in whole(*a) if not one_walk_short(w)]
    )
    assert start.main([str(archive), "race-cma"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("sec9_start: ") and "9 of 10 episodes" in err
    assert len(err.strip().splitlines()) == 1


def test_the_robust_start_gait_is_the_one_its_rule_chooses_from_the_group_robust():
    """scripts/sec9/*-from-robust.toml are what sec9.sh writes from the committed
    archive of the group robust: sec9_start's files, every digit."""
    from tests.repo_scripts import ROOT

    start = load_script("scripts/sec9_start.py")
    archive = ROOT / "docs/data/robust/robust.jsonl.xz"
    rows, params = start.choose(archive, "race-cma-robust")
    assert len(rows) == 10 and all(n == 10 for *_, n in rows)
    for name in ("real-race-cma-from-robust", "real-from-robust"):
        written = start.configuration(
            ROOT / f"scripts/sec9/{name.removesuffix('-from-robust')}-from-model.toml",
            name,
            f"the race-cma-robust gait of {archive.name}",
            params,
        )
        assert (ROOT / f"scripts/sec9/{name}.toml").read_text() == written, name


def test_each_comparison_waits_for_ten_runs_a_side_then_reads_the_exact_u_test():
    from gaitopt.report.stats import mann_whitney_u

    make = _make()
    c = make.COMPARISONS[0]
    assert (c.a, c.b) == ("race-cma2", "race-cma")
    low = [0.00 + 0.01 * i for i in range(10)]
    high = [0.30 + 0.01 * i for i in range(10)]
    falls = {c.a_prefix: [20] * 10, c.b_prefix: [30] * 10}
    waiting = make.comparison(c, {c.a_prefix: low[:3], c.b_prefix: high}, falls)
    assert "waiting for 10 finished runs a side (race-cma2 3, race-cma 10)" in waiting
    behind = make.comparison(c, {c.a_prefix: low, c.b_prefix: high}, falls)
    p = mann_whitney_u(low, high, exact=True).p_value
    assert p < 0.05 and "**race-cma2 behind**" in behind
    assert "P(race-cma2 > race-cma) = 0.00" in behind
    assert "race-cma2 +4 % (falls spent 20), race-cma +34 % (falls spent 30)" in behind
    assert "**race-cma2 ahead**" in make.comparison(c, {c.a_prefix: high, c.b_prefix: low}, falls)
    mixed = [v + 0.005 for v in low]  # interleaved with low: no difference
    level = make.comparison(c, {c.a_prefix: mixed, c.b_prefix: low}, falls)
    assert "**level (no difference found" in level
    # the second question reads other runs: PGRL 2's 1000 trials
    second = make.COMPARISONS[1]
    assert second.a_prefix == c.b_prefix and second.b_prefix == "sec9-pgrl2-"
    assert "(race-cma (200 trials) 0, PGRL 2 (1000 trials) 0)" in make.comparison(second, {}, {})
