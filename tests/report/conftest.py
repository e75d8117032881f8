"""A tiny real experiment on the simulated robot, shared by the report's tests."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import pytest

TINY_TOML = """
description = "tiny: PGRL with and without the phase reset, 0.3 m trials"

[defaults]
budget_trials = 4
parameters = { set = "P1" }
start = "hand-tuned"
optimizer = { method = "pgrl", preset = "pgrl" }
trial = { d_exp_m = 0.3, time_limit_s = 8.0 }
protocol = { episodes = 1, top_k = 2, reevals = 2 }

[[configuration]]
name = "pgrl-pr"
description = "phase reset on"

[[configuration]]
name = "pgrl-nopr"
description = "phase reset off"
trial = { phase_reset = false }
"""


@pytest.fixture(scope="session")
def tiny_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A database with a finished two-configuration experiment (16 short trials)."""
    from gaitopt.cli import main

    folder = tmp_path_factory.mktemp("tiny")
    config = folder / "tiny.toml"
    config.write_text(TINY_TOML)
    db = folder / "tiny.sqlite"
    code = main(["experiment", str(config), "--db", str(db), "--workers", "1", "--quiet"])
    assert code == 0
    return db


@pytest.fixture(scope="session")
def base_run(tiny_db: Path):
    """The tiny experiment's first run (report.data.RunData), to craft runs from."""
    from gaitopt.experiments.opening import open_store
    from gaitopt.report import data

    with open_store(tiny_db, create=False) as store:
        [experiment] = data.load_experiments(store)
    return experiment.runs[0]


def need(what: str, found: bool) -> None:
    """Skip a test whose tool is missing here; under CI (CI=true) fail instead."""
    if found:
        return
    message = (
        f"{what} is not installed (pip install -e '.[report]'; .ci/install-system-packages.sh)"
    )
    if os.environ.get("CI"):
        pytest.fail(message)
    pytest.skip(message)


def need_module(name: str) -> None:
    import importlib.util

    need(name, importlib.util.find_spec(name) is not None)


def chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    need("chromium", path is not None)
    return str(path)


def headless_env() -> dict[str, str]:
    """The environment of a subprocess that renders offscreen (no display, EGL)."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.setdefault("MUJOCO_GL", "egl")
    env.setdefault("PYOPENGL_PLATFORM", env["MUJOCO_GL"])
    return env


def gaitopt_command(*args: str) -> list[str]:
    return [sys.executable, "-m", "gaitopt.cli", *args]
