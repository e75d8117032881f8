"""docs/real-robot.md: its driver skeleton is a working driver, its options exist."""

from __future__ import annotations

import json
import re
import shlex
import socketserver
import sys
import threading
from pathlib import Path

import pytest

from gaitopt.cli import build_parser, main
from gaitopt.experiments.opening import open_store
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


@pytest.mark.parametrize(
    "command", ["start", "next", "record", "discard", "void", "status", "run", "serve"]
)
def test_every_option_the_page_names_exists(command):
    text = DOC.read_text()
    used = set(re.findall(rf"gaitopt robot {command} \S+((?: --[a-z-]+(?: \S+)?)*)", text))
    options = {o for group in used for o in re.findall(r"--[a-z-]+", group)}
    parser = build_parser()
    robot = parser._subparsers._group_actions[0].choices["robot"]
    sub = robot._subparsers._group_actions[0].choices[command]
    known = {s for a in sub._actions for s in a.option_strings}
    assert options <= known, options - known


# --- section 12, "Your own walk engine": its files and commands, run as written ----------


def own_engine_section() -> str:
    text = DOC.read_text()
    start = text.index("## 12. Your own walk engine")
    end = text.find("\n## 13. ", start)
    return text[start : end if end >= 0 else len(text)]


def blocks(kind: str, text: str) -> list[str]:
    """The bodies of the fenced blocks of ``text`` whose info string is ``kind``."""
    found: list[str] = []
    info, body = None, []
    for line in text.splitlines():
        if line.startswith("```"):
            if info is None:
                info, body = line[3:].strip(), []
            else:
                if info == kind:
                    found.append("\n".join(body) + "\n")
                info = None
        elif info is not None:
            body.append(line)
    return found


def command_blocks(text: str) -> list[tuple[list[str], list[str]]]:
    """(commands, the output shown after them) of every block of ``gaitopt`` commands."""
    plain = blocks("", text)
    pairs = []
    for i, block in enumerate(plain):
        lines = block.splitlines()
        if lines and all(re.match(r"(\w+=\S+ )?gaitopt ", line) for line in lines):
            shown = plain[i + 1].splitlines() if i + 1 < len(plain) else []
            is_output = shown and not shown[0].startswith("gaitopt ")
            pairs.append((lines, shown if is_output else []))
    return pairs


def run_commands(commands: list[str], capsys) -> list[str]:
    """Run ``gaitopt`` command lines in this process; their stdout lines."""
    out = []
    for line in commands:
        argv = shlex.split(line)
        while "=" in argv[0]:  # VAR=value before the command: set by the test itself
            argv.pop(0)
        assert argv[0] == "gaitopt"
        assert main(argv[1:]) == 0, line
        out += capsys.readouterr().out.splitlines()
    return out


def assert_shown(shown: list[str], actual: list[str]) -> None:
    """Every line the page shows (but '...') is a line the commands printed, in order."""
    rest = iter(actual)
    for line in shown:
        if line != "...":
            assert any(a == line for a in rest), f"not printed (in order): {line!r}\n{actual}"


class PretendEngine(socketserver.StreamRequestHandler):
    """The robot's side of the page's driver: one JSON order in, one answer out."""

    answers = iter(
        [
            {"distance_m": 3.0, "time_s": 10.5, "fell": False},
            {"distance_m": 2.1, "time_s": 8.0, "fell": True},
        ]
    )
    orders: list[dict] = []

    def handle(self) -> None:
        self.orders.append(json.loads(self.rfile.readline()))
        self.wfile.write((json.dumps(next(self.answers)) + "\n").encode())


def test_the_own_engine_section_runs_as_written(tmp_path, monkeypatch, capsys):
    section = own_engine_section()
    engine_toml, subset_toml = blocks("toml", section)
    [driver_source] = blocks("python", section)
    pairs = command_blocks(section)
    monkeypatch.chdir(tmp_path)
    Path("quintic-walk.toml").write_text(engine_toml)

    # operator mode: start and next, then records and status; the page's output
    (start_next, shown), (records, shown_records) = pairs[0], pairs[1]
    assert_shown(shown, run_commands(start_next, capsys))
    # the request file, as the page shows it (its "..." entries aside); a record removes it
    written = json.loads(Path("runs/quintic.next.json").read_text())
    assert_shown(shown_records, run_commands(records, capsys))
    assert not Path("runs/quintic.next.json").exists()
    [request_json] = blocks("json", section)
    page = json.loads(request_json)
    for key, value in page.items():
        if key == "space":
            assert written["space"][0] == value[0] and len(written["space"]) == 4
        elif key not in ("...", "trial"):
            assert written[key] == value, key

    # program mode: the driver, against a pretend engine on a local port
    with socketserver.TCPServer(("127.0.0.1", 0), PretendEngine) as server:
        threading.Thread(target=server.serve_forever, daemon=True).start()
        monkeypatch.setenv("ROBOT_ADDRESS", f"127.0.0.1:{server.server_address[1]}")
        Path("quintic_driver.py").write_text(driver_source)
        monkeypatch.setattr(sys, "path", list(sys.path))
        monkeypatch.delitem(sys.modules, "quintic_driver", raising=False)
        (run_line, shown_run) = pairs[2]
        assert_shown(shown_run, run_commands(run_line, capsys))
        server.shutdown()
    sys.modules.pop("quintic_driver", None)
    assert [o["trial"] for o in PretendEngine.orders] == [3, 4]
    gait = PretendEngine.orders[0]["gait"]
    assert set(gait) == {"walk/freq", "walk/foot_rise", "balance/kp_roll", "walk/trunk_pitch"}
    assert gait["walk/trunk_pitch"] == 0.05 and 1.0 <= gait["walk/freq"] <= 3.0

    # the error line the page shows, for low and high swapped
    bad = tmp_path / "bad"
    bad.mkdir()
    monkeypatch.chdir(bad)
    Path("quintic-walk.toml").write_text(
        engine_toml.replace("low = 0.04\nhigh = 0.12", "low = 0.12\nhigh = 0.04")
    )
    [error_line] = [line for line in blocks("", section)[0].splitlines() if line]
    assert main(["robot", "start", "quintic", "--config", "quintic-walk.toml"]) == 2
    assert capsys.readouterr().err == error_line + "\n"

    # the simulated side: the page's subset file and commands (small budgets, 0.5 m)
    monkeypatch.chdir(tmp_path)
    Path("sim-subset.toml").write_text(subset_toml.replace("d_exp_m = 3.0", "d_exp_m = 0.5"))
    (sim_lines, _) = pairs[3]
    small = {  # one trial each (the last --episodes wins)
        "optimize": ["--trials", "1", "--workers", "1", "--quiet"],
        "experiment": ["--episodes", "1", "--trials", "1", "--top", "1", "--reevals", "1"],
        "start": ["--trials", "1"],
    }
    for line in sim_lines:
        words = line.split()
        key = words[2] if words[1] == "robot" else words[1]
        run_commands([" ".join(words + small.get(key, []) + ["--quiet"] * (key == "run"))], capsys)
    with open_store("runs/subset.sqlite", create=False) as store:  # the declared names only
        [trial] = store.search_trials("subset", 0).values()
    assert list(trial.params) == ["psi", "k_r", "t_trans"] and trial.params["t_trans"] == 0.1
