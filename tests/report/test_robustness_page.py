"""docs/robustness.md's tables come from the committed stress results."""

from __future__ import annotations

from tests.repo_scripts import load_script


def _make():
    return load_script("docs/make_robustness.py")


def _cell(gait: str, condition: str, falls: int, speed: float) -> dict:
    return {
        "gait": gait,
        "condition": condition,
        "walks": 20,
        "falls": falls,
        "median_speed_mps": speed,
    }


def test_a_runs_episodes_are_summarised_against_the_hand_tuned_gait():
    result = {
        "seeds": [0, 19],
        "d_exp_m": 4.5,
        "cells": [
            _cell("hand-tuned", "model", 0, 0.10),
            _cell("race-cma e1", "model", 1, 0.20),
            _cell("race-cma e2", "model", 5, 0.16),
            _cell("race-cma e3", "model", 2, 0.18),
            _cell("hand-tuned", "robot B", 1, 0.08),
            _cell("race-cma e1", "robot B", 9, 0.04),
            _cell("race-cma e2", "robot B", 20, 0.02),
            _cell("race-cma e3", "robot B", 3, 0.08),
        ],
    }
    lines = _make().table(result).splitlines()
    assert lines[0] == "| condition | hand-tuned | race-cma (3 episodes) |"
    assert lines[2] == (
        "| model | 0/20, 10.0 cm/s | 1 to 5/20 (median 2; 2 at <= 2), 18.0 cm/s, 1.80x |"
    )
    assert lines[3].startswith("| robot B | 1/20, 8.0 cm/s | 3 to 20/20 (median 9; 0 at <= 2)")
    assert lines[3].endswith(", 0.50x |")


def test_the_page_is_current():
    make = _make()
    page = make.PAGE.read_text(encoding="utf-8")
    assert make.render(page) == page, (
        "docs/robustness.md is stale: run python docs/make_robustness.py"
    )


def _ladder(gait: str, falls: int, speed: float, hand_speed: float = 0.10) -> list[dict]:
    """One gait's cells over the goal's family, the same falls and speed in each."""
    make = _make()
    cells = [_cell(gait, c, falls, speed) for c in make.GOAL_CONDITIONS]
    if gait == "hand-tuned":
        cells = [_cell(gait, c, 0, hand_speed) for c in make.GOAL_CONDITIONS]
    return cells


def test_the_goal_needs_speed_on_the_model_and_few_falls_and_speed_everywhere():
    make = _make()
    reference = {c["condition"]: c for c in _ladder("hand-tuned", 0, 0.10)}
    good = {c["condition"]: c for c in _ladder("g", 2, 0.17)}
    assert make.meets_goal(good, reference)["all"]
    slow = {c["condition"]: c for c in _ladder("g", 0, 0.15)}  # 1.5x: not 1.6x
    assert make.meets_goal(slow, reference) == {
        "speed": False,
        "falls": True,
        "speed in each": True,
        "all": False,
    }
    one_bad = dict(good)
    one_bad["robot B"] = _cell("g", "robot B", 3, 0.17)  # 3 falls in one condition
    assert not make.meets_goal(one_bad, reference)["falls"]
    slow_there = dict(good)
    slow_there["friction 0.5"] = _cell("g", "friction 0.5", 0, 0.13)  # 1.3x there
    parts = make.meets_goal(slow_there, reference)
    assert parts["speed"] and parts["falls"] and not parts["speed in each"]


def test_the_goal_table_counts_episodes_and_tests_robust_against_paper_runs():
    make = _make()
    cells = _ladder("hand-tuned", 0, 0.10)
    for e in range(1, 6):
        robust = _ladder(f"race-cma-robust e{e} @200", 0, 0.17)
        robust[-1] = _cell(f"race-cma-robust e{e} @200", "robot B", e - 1, 0.17)
        cells += robust + _ladder(f"race-cma e{e} @200", 5 + e, 0.20)
    text = make.goal_table({"seeds": [0, 19], "d_exp_m": 4.5, "cells": cells})
    lines = text.splitlines()
    assert make.GOAL_CONDITIONS[-1] == "robot B"
    assert "| race-cma-robust @200 | 5 | 3/5 | 5/5 | 3/5 | 5/5 |" in lines
    assert "| race-cma @200 | 5 | 0/5 | 5/5 | 0/5 | 5/5 |" in lines
    test = next(x for x in lines if x.startswith("| race-cma-robust @200 against race-cma @200"))
    # falls summed over the ladder: 0 to 4 against 42 to 70, no ties: the exact p of
    # 5 against 5 values all below, 2 / C(10, 5)
    assert f"| 2 against 56 | 0.00 | {2 / 252:.2g} |" in test
    assert "| 17.0 against 20.0 |" in test


def test_a_team_robots_payload_is_in_the_goals_family_whatever_its_size():
    make = _make()
    assert make.in_goal("payload 0.1 kg") and make.in_goal("payload 0.24 kg")
    assert not make.in_goal("pushes 3.3x") and not make.in_goal("robot B, pushes 2x")
    reference = {c["condition"]: c for c in _ladder("hand-tuned", 0, 0.10)}
    good = {c["condition"]: c for c in _ladder("g", 0, 0.17)}
    for cells in (reference, good):  # kid-big's ladder names its payload for its mass
        cells["payload 0.24 kg"] = {**cells.pop("payload 0.1 kg"), "condition": "payload 0.24 kg"}
    assert make.meets_goal(good, reference)["all"]
    good["payload 0.24 kg"] = _cell("g", "payload 0.24 kg", 5, 0.17)
    assert not make.meets_goal(good, reference)["falls"]
