"""docs/real-robot.md: its driver skeleton is a working driver, its options exist."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from gaitopt.cli import build_parser
from gaitopt.lab.driver import RobotDriver, load_driver
from gaitopt.lab.measurement import Measurement

DOC = Path(__file__).resolve().parents[2] / "docs" / "real-robot.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)


def test_the_driver_skeleton_works_as_written(tmp_path, monkeypatch):
    (tmp_path / "my_robot.py").write_text(python_blocks()[0])
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", list(sys.path))
    monkeypatch.delitem(sys.modules, "my_robot", raising=False)
    worker, driver = load_driver("my_robot:MyRobot")
    assert worker == "driver:my_robot:MyRobot" and isinstance(driver, RobotDriver)
    answers = iter(["0.4 5 fell"])
    monkeypatch.setattr("builtins.input", lambda prompt="": next(answers))

    class Request:  # the fields the skeleton reads
        trial, d_exp_m = 1, 3.0

        class params:  # noqa: N801
            @staticmethod
            def as_dict() -> dict[str, float]:
                return {"psi": 1.6}

    assert driver.run_trial(Request()) == Measurement(0.4, 5.0, fell=True)
    sys.modules.pop("my_robot", None)


@pytest.mark.parametrize("command", ["start", "next", "record", "discard", "void", "status", "run"])
def test_every_option_the_page_names_exists(command):
    text = DOC.read_text()
    used = set(re.findall(rf"gaitopt robot {command} \S+((?: --[a-z-]+(?: \S+)?)*)", text))
    options = {o for group in used for o in re.findall(r"--[a-z-]+", group)}
    parser = build_parser()
    robot = parser._subparsers._group_actions[0].choices["robot"]
    sub = robot._subparsers._group_actions[0].choices[command]
    known = {s for a in sub._actions for s in a.option_strings}
    assert options <= known, options - known
