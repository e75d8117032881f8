"""constraints.txt (the study's library versions), `make`'s use of it, gaitopt --version."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

from gaitopt.versions import LIBRARIES, library_versions

ROOT = Path(__file__).resolve().parents[1]


def _pins() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, version = re.fullmatch(r"([A-Za-z0-9_.-]+)==([0-9][0-9A-Za-z.]*)", line).groups()
            pins[name.lower()] = version
    return pins


def _requirement_names() -> set[str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        reqs += extra
    return {re.match(r"[A-Za-z0-9_.-]+", r).group(0).lower() for r in reqs}


def test_constraints_pin_every_library_that_shapes_trials_and_asks():
    pins = _pins()
    assert set(LIBRARIES) <= set(pins)
    # a pin of a distribution gaitopt does not ask for is a typo; mujoco-core comes with
    # mujoco, scipy with the peers (Optuna, Nevergrad)
    assert set(pins) - {"mujoco-core", "scipy"} <= _requirement_names()
    assert pins["mujoco-core"] == pins["mujoco"]


def test_make_installs_with_the_constraints():
    makefile = (ROOT / "Makefile").read_text()
    installs = [line for line in makefile.splitlines() if "pip install" in line and "-e" in line]
    assert installs and all("-c constraints.txt" in line for line in installs)


def test_version_prints_the_installed_libraries_on_one_line():
    out = subprocess.run(
        [sys.executable, "-m", "gaitopt.cli", "--version"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    [line] = out.stdout.splitlines()
    assert line.startswith("gaitopt ")
    assert f"mujoco {metadata.version('mujoco')}" in line
    for name, version in library_versions().items():
        assert f"{name} {version}" in line
