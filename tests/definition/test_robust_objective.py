"""The robust objective: each walk's robot and world drawn from a family by its seed."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time

import pytest

from gaitopt.definition import objective as objectives
from gaitopt.definition.family import CARRY_OVER, FAMILIES
from gaitopt.definition.table import definition_from_table
from gaitopt.definition.trial import TrialDefinition
from gaitopt.params import DEFAULTS

from ..experiments.test_cli import _run_cli, _stored_trials, dump

ROBUST = TrialDefinition(objective=objectives.ObjectiveSpec("robust"))


def test_each_walks_draw_is_a_pure_function_of_its_seed_and_inside_the_family():
    scorer = ROBUST.scorer
    first = [scorer.plan(ROBUST, s)[0][0] for s in range(40)]
    again = [scorer.plan(ROBUST, s)[0][0] for s in range(40)]
    assert first == again
    assert len({d.robot for d in first}) == 40  # every seed its own robot
    for d in first:
        values = dict(d.robot.overrides)
        for field, low, high in CARRY_OVER.robot:
            assert low <= values[field] <= high
        assert 0.45 <= d.world.friction_range[0] <= 0.65 <= d.world.friction_range[1]
        assert 1.5 <= d.world.push_force_max_n <= 3.5
        assert d.objective == ROBUST.objective  # the draw changes robot and world only
    pushes = [d.world.push_force_max_n for d in first]
    assert max(pushes) - min(pushes) > 1.0  # the range is used, not one corner of it


def test_a_robust_walk_is_the_paper_walk_on_the_drawn_robot_with_the_same_seed():
    from gaitopt.sim.trial import run_trial

    definition = ROBUST.replace(d_exp_m=0.3, time_limit_s=6.0)
    drawn, seed = definition.scorer.plan(definition, 7)[0]
    assert seed == 7
    robust = run_trial(DEFAULTS, definition, 7)
    plain = run_trial(DEFAULTS, drawn.replace(objective=objectives.NOMINAL), 7)
    assert robust == plain.__class__(**{**plain.as_dict(), "wall_s": robust.wall_s})


def test_a_configuration_chooses_it_and_a_bad_family_is_refused():
    d = definition_from_table({"objective": {"name": "robust", "family": "carry-over"}})
    assert d.objective.name == "robust" and isinstance(d.scorer, objectives.RobustWalk)
    with pytest.raises(ValueError, match="unknown family 'moon'; known: carry-over"):
        definition_from_table({"objective": {"name": "robust", "family": "moon"}})
    assert set(FAMILIES) == {"carry-over"}


def test_the_family_is_wider_than_the_stress_ladder():
    """The conditions a gait must survive lie inside what it was optimised on."""
    from gaitopt.stress.conditions import default_ladder

    ranges = {f: (lo, hi) for f, lo, hi in CARRY_OVER.robot}
    for condition in default_ladder():
        for field, value in condition.robot.overrides:
            low, high = ranges[field]
            assert low <= value <= high, (condition.name, field)
    assert CARRY_OVER.world[0][1] <= 0.5  # friction down to 0.5
    assert math.isclose(dict((f, hi) for f, _, hi in CARRY_OVER.world)["push_force_max_n"], 3.5)


ROBUST_TOML = """
[[configuration]]
name = "robust-kill"
budget_trials = 16
optimizer = { method = "random" }
protocol = { episodes = 1, top_k = 2, reevals = 2 }
[configuration.trial]
d_exp_m = 0.2
time_limit_s = 4.0
[configuration.trial.objective]
name = "robust"
"""


def test_a_robust_run_killed_mid_run_resumes_bit_for_bit(tmp_path):
    toml = tmp_path / "robust.toml"
    toml.write_text(ROBUST_TOML)
    args = ["experiment", str(toml), "--workers", "2", "--quiet"]
    reference = tmp_path / "reference.sqlite"
    done = subprocess.run(
        [sys.executable, "-m", "gaitopt.cli", *args, "--db", str(reference)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    expected = dump(reference)
    total = len(expected[0])
    db = tmp_path / "killed.sqlite"
    proc = _run_cli([*args, "--db", str(db)], tmp_path)
    deadline = time.monotonic() + 120
    while _stored_trials(db) < total // 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    killed_at = _stored_trials(db)
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    assert 0 < killed_at < total
    final = subprocess.run(
        [sys.executable, "-m", "gaitopt.cli", *args, "--db", str(db)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert final.returncode == 0, final.stderr
    assert dump(db) == expected
