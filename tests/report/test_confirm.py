"""race-cma's lead on episodes of its own (group confirm): the verdicts and the page."""

from __future__ import annotations

import numpy as np
import pytest

from gaitopt.experiments import config as cfg
from gaitopt.experiments.opening import open_store
from gaitopt.report import confirm, stats, team
from tests.report.helpers import findings_of, run_group

D1, D2 = confirm.QUESTIONS
HIGH = tuple(1.30 + 0.01 * i for i in range(25))
LOW = tuple(1.00 + 0.01 * i for i in range(25))


def entry(run, values, at_trials=1000, kind="recommended", group=confirm.GROUP):
    return team.TeamEntry(run, kind, at_trials, values, group=group)


def finished(n=25):
    return {D1.own: (n, n), D1.other: (n, n)}


def test_race_cma_clearly_ahead_is_confirmed_and_clearly_behind_contradicted():
    ahead = confirm.answer(D1, [entry(D1.own, HIGH), entry(D1.other, LOW)], finished())
    assert ahead.verdict == "confirmed" and ahead.test is not None
    assert ahead.test.p_value < stats.ALPHA and ahead.test.p_a_beats_b > 0.9
    behind = confirm.answer(D1, [entry(D1.own, LOW), entry(D1.other, HIGH)], finished())
    assert behind.verdict == "contradicted" and behind.note == "the paper method ahead"


def test_overlapping_episode_values_are_not_confirmed():
    rng = np.random.default_rng(3)
    same = tuple(rng.normal(1.3, 0.05, 25))
    shifted = tuple(v + 0.005 for v in rng.normal(1.3, 0.05, 25))
    a = confirm.answer(D1, [entry(D1.own, shifted), entry(D1.other, same)], finished())
    assert a.test is not None and a.test.p_value >= stats.ALPHA
    assert (a.verdict, a.note) == ("not confirmed", "no difference found")


def test_no_verdict_before_every_episode_is_run_and_re_evaluated():
    both = [entry(D1.own, HIGH), entry(D1.other, LOW)]
    running = confirm.answer(D1, both, {D1.own: (25, 25), D1.other: (20, 25)})
    assert running.verdict == "no verdict yet" and running.note == f"{D1.other}: 20/25 episodes"
    assert running.test is not None  # the numbers are shown, the verdict waits
    partly = confirm.answer(D1, [entry(D1.own, HIGH[:24]), entry(D1.other, LOW)], finished())
    assert partly.verdict == "no verdict yet"
    assert partly.note.startswith(f"{D1.own}: 24/25 recommendations re-evaluated")
    missing = confirm.answer(D1, both[:1], {D1.own: (25, 25)})
    assert missing.note == f"{D1.other}: no run (gaitopt experiment confirm)"


def test_only_the_questions_budget_kind_and_group_count():
    wrong = [
        entry(D1.own, HIGH, at_trials=200),
        entry(D1.own, HIGH, kind="top-k"),
        entry(D1.own, HIGH, group="peers"),
        entry(D1.other, LOW),
    ]
    a = confirm.answer(D1, wrong, finished())
    assert a.own is None and a.verdict == "no verdict yet"


def test_the_questions_are_the_shipped_groups_configurations():
    group = cfg.builtin_groups()[confirm.GROUP]
    by_name = {c.name: c for c in group.configurations}
    for q in confirm.QUESTIONS:
        own, other = by_name[q.own], by_name[q.other]
        assert own.optimizer.method == team.OWN_METHOD != other.optimizer.method
        assert own.budget_trials == other.budget_trials == q.at_trials
        assert own.protocol.episodes == other.protocol.episodes == q.planned_episodes
        assert own.parameter_set == other.parameter_set
    assert {c.name for c in group.configurations} == {
        n for q in confirm.QUESTIONS for n in (q.own, q.other)
    }


CONFIRM_TOML = f"""
description = "the confirmatory pairs on a synthetic problem"
[defaults]
budget_trials = 200
problem = {{ name = "cliff", n_dims = 3 }}
protocol = {{ episodes = 3, top_k = 2, reevals = 2 }}
[[configuration]]
name = "{D2.own}"
optimizer = {{ method = "race-cma" }}
[[configuration]]
name = "{D2.other}"
optimizer = {{ method = "pso", preset = "pso1" }}
"""


def test_findings_answers_the_questions_once_the_recommendations_are_re_evaluated(tmp_path, capsys):
    from gaitopt.cli import main
    from gaitopt.experiments import reevaluate

    db = run_group(tmp_path, "confirm", CONFIRM_TOML)
    out = findings_of(db, capsys)
    section = out.split("## race-cma's lead on episodes of its own (group confirm)")[1]
    section = section.split("## The runs")[0]
    rows = {line.split(" | ")[0]: line for line in section.splitlines() if line.startswith("| D")}
    assert f"{D1.own}: no run (gaitopt experiment confirm)" in rows["| D1"]
    assert "recommendations re-evaluated (gaitopt reevaluate --group confirm)" in rows["| D2"]
    assert (
        main(["reevaluate", "--db", str(db), "--group", str(tmp_path / "confirm.toml"), "--quiet"])
        == 0
    )
    capsys.readouterr()
    assert main(["findings", "--db", str(db)]) == 0
    section = capsys.readouterr().out.split("(group confirm)")[1].split("## The runs")[0]
    [d2] = [line for line in section.splitlines() if line.startswith("| D2")]
    with open_store(db, read_only=True) as store:
        own = team.episode_values(
            "recommended", reevaluate.reevaluated(store, D2.own, "recommended", 200)
        )
        other = team.episode_values(
            "recommended", reevaluate.reevaluated(store, D2.other, "recommended", 200)
        )
    assert len(own) == len(other) == 3
    q1, q3 = np.percentile(own, [25, 75])
    assert f"| {np.median(own):.3f} [{q1:.3f}, {q3:.3f}], 3 ep., falls " in d2
    expected = confirm.answer(
        D2,
        [entry(D2.own, own, 200), entry(D2.other, other, 200)],
        {D2.own: (3, 3), D2.other: (3, 3)},
    )
    assert expected.verdict != "no verdict yet"
    assert f"**{expected.verdict}**" in d2
    # beside the questions: each run's K best by the median and by the mean, with falls
    with open_store(db, read_only=True) as store:
        top = reevaluate.reevaluated(store, D2.own, "top-k", 200)
    means = team.episode_values("top-k-mean", top)
    [line] = [
        x for x in section.splitlines() if x.startswith(f"| 200 | {D2.own} | ") and "(mean)" in x
    ]
    assert f"| {np.mean(means):.3f} | {sum(r.fell for r in top)} of {len(top)} |" in line


def test_the_readings_table_shows_every_reading_of_the_group_only():
    rec = entry(D1.own, HIGH)
    top = entry(D1.own, LOW, kind="top-k-mean")
    other = entry("pgrl", LOW, group="fig2")
    table = confirm.readings_table([top, other, rec])
    lines = table.splitlines()[2:]
    assert len(lines) == 2 and "its recommendation" in lines[0] and "(mean)" in lines[1]
    assert f"| {np.mean(LOW):.3f} |" in lines[1]
    assert confirm.readings_table([other]) == ""


def test_the_findings_page_has_no_confirm_section_without_its_runs(tiny_db, capsys):
    from gaitopt.cli import main

    assert main(["findings", "--db", str(tiny_db)]) == 0
    assert "group confirm" not in capsys.readouterr().out


@pytest.mark.parametrize("question", confirm.QUESTIONS, ids=lambda q: q.key)
def test_the_planned_episodes_give_the_power_the_docs_say(question):
    # Noether: n = (z_0.975 + z_0.8)^2 / (6 (P - 1/2)^2) at the effect the team's
    # table measured (P(A > B) 0.73 against PGRL at 1000, 0.69 against PSO 1 at 200)
    from statistics import NormalDist

    p = {1000: 0.73, 200: 0.69}[question.at_trials]
    z = NormalDist().inv_cdf(0.975) + NormalDist().inv_cdf(0.8)
    assert question.planned_episodes == round(z * z / (6 * (p - 0.5) ** 2))


@pytest.mark.parametrize(
    "name, original, differs",
    [
        ("confirm-race-cma", "race-cma", {"name"}),
        ("confirm-pgrl", "pgrl", {"name"}),
        ("confirm-race-cma-200", "race-cma-200", {"name"}),
        ("confirm-pso1-200", "pso1", {"name", "budget_trials"}),
    ],
)
def test_each_run_is_the_team_tables_configuration_under_a_new_name(name, original, differs):
    # a new name gives new seeds; everything else (problem, start, trials, protocol's
    # K and R, seed) is the run of fig2 or peers whose lead it tests again
    by_name = {c.name: c for g in cfg.builtin_groups().values() for c in g.configurations}
    new, old = by_name[name].identity(), by_name[original].identity()
    assert {k for k in new.keys() | old.keys() if new.get(k) != old.get(k)} == differs
