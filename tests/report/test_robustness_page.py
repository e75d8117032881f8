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
