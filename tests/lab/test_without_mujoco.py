"""Robot mode on a field laptop without MuJoCo (``pip install gaitopt[field]``, no
``[sim]``): every ``gaitopt robot`` command, the server and a client work; the
simulator's commands say in one line what to install.

MuJoCo is made absent by an import hook (a ``sitecustomize`` module on the path of
each child process) that refuses ``mujoco`` as a missing package would.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.lab import declared
from tests.lab.field import ROOT, free_port, load_example, need_field

NO_MUJOCO = """
import importlib.abc, sys

class _NoMujoco(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "mujoco" or name.startswith("mujoco."):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)

sys.meta_path.insert(0, _NoMujoco())
"""

# After the command: fail if anything imported mujoco after all.
CHECK = """
import sys
from gaitopt.cli import main
code = main(sys.argv[1:])
assert not [m for m in sys.modules if m.split(".")[0] == "mujoco"], "mujoco was imported"
sys.exit(code)
"""


@pytest.fixture
def env(tmp_path) -> dict[str, str]:
    hook = tmp_path / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(NO_MUJOCO)
    path = [str(hook), str(ROOT / "src"), str(ROOT), os.environ.get("PYTHONPATH", "")]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in path if p)}


def _gaitopt(env, *argv) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", CHECK, *(str(a) for a in argv)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_the_hook_makes_mujoco_absent(env):
    out = subprocess.run(
        [sys.executable, "-c", "import mujoco"], env=env, capture_output=True, text=True
    )
    assert out.returncode == 1 and "No module named 'mujoco'" in out.stderr


@pytest.mark.parametrize("config", ["real", "space.toml"])
def test_every_robot_command_runs_without_mujoco(tmp_path, env, config):
    db = tmp_path / "runs" / "gaitopt.sqlite"
    space = declared.write_space(tmp_path / "space.toml")
    if config != "real":
        config = str(space)
    run = ["--db", db]
    assert (
        _gaitopt(env, "robot", "start", "r", *run, "--config", config, "--trials", 4).returncode
        == 0
    )
    request = _gaitopt(env, "robot", "next", "r", *run, "--json")
    assert request.returncode == 0, request.stderr
    params = json.loads(request.stdout)["params"]
    done = _gaitopt(env, "robot", "record", "r", *run, "--distance", "1.2", "--time", "6",
                    "--fell")  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert _gaitopt(env, "robot", "next", "r", *run).returncode == 0
    assert _gaitopt(env, "robot", "discard", "r", *run, "--why", "cable").returncode == 0
    assert _gaitopt(env, "robot", "void", "r", *run, "--trial", 1, "--why", "typo").returncode == 0
    status = _gaitopt(env, "robot", "status", "r", *run, "--json", "--no-plot")
    assert status.returncode == 0, status.stderr
    answer = json.loads(status.stdout)
    assert (answer["discarded"], answer["voided"], answer["recorded"]) == (1, 1, 0)
    assert set(answer["policy_params"]) == set(params)


def test_the_simulator_commands_say_what_to_install(env, tmp_path):
    for argv in (["walk"], ["robot", "run", "r", "--db", tmp_path / "x.sqlite", "--driver", "sim"]):
        if argv[0] == "robot":
            _gaitopt(env, "robot", "start", "r", "--db", tmp_path / "x.sqlite", "--trials", 2)
        out = _gaitopt(env, *argv)
        assert out.returncode == 2, (argv, out.stderr)
        [line] = out.stderr.splitlines()
        assert "mujoco" in line.lower(), line


def test_the_server_and_the_client_run_without_mujoco(tmp_path, env):
    need_field()
    db = tmp_path / "gaitopt.sqlite"
    space = declared.write_space(tmp_path / "space.toml", trials=3)
    assert _gaitopt(env, "robot", "start", "r", "--db", db, "--config", space).returncode == 0
    port = free_port()
    server = subprocess.Popen(
        [sys.executable, "-c", CHECK, "robot", "serve", "r", "--db", str(db), "--port", str(port)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        client = load_example("robot_client")
        log: list[str] = []

        def walk(gait, d_exp_m):
            distance_m, time_s, fell = declared.walk(gait)
            return {"distance_m": distance_m, "time_s": time_s, "fell": fell}

        connection = client.Client(f"http://127.0.0.1:{port}", retry_for_s=120, log=log.append)
        assert client.run(connection, walk) == 3
    finally:
        server.send_signal(signal.SIGINT)  # Ctrl-C: serve returns, then CHECK runs
        out, err = server.communicate(timeout=60)
    assert server.returncode == 0, err
    assert "mujoco was imported" not in err and "Traceback" not in err
    assert "serving run 'r'" in out and "stopped; every recorded trial is stored" in out
    assert any("is finished: 3 trials" in line for line in log)


def test_the_core_install_does_not_need_mujoco():
    import tomllib

    project = tomllib.loads((Path(ROOT) / "pyproject.toml").read_text())["project"]
    assert not [d for d in project["dependencies"] if d.lower().startswith("mujoco")]
    assert any(d.startswith("mujoco") for d in project["optional-dependencies"]["sim"])
    makefile = (Path(ROOT) / "Makefile").read_text()
    run_extras = next(line for line in makefile.splitlines() if line.startswith("RUN_EXTRAS"))
    test_extras = next(line for line in makefile.splitlines() if line.startswith("TEST_EXTRAS"))
    assert "sim" in run_extras.split("=")[1].strip().split(",")
    assert {"sim", "field", "browser"} <= set(test_extras.split("=")[1].strip().split(","))
