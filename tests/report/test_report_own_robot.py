"""gaitopt report of a run on a team's robot (``examples/robots/kid_big``, a copy in a
temporary folder): its best gait replayed and filmed on that robot, Table II in the
robot's scaled ranges, and a page still written once the robot's file has changed."""

from __future__ import annotations

import html
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from gaitopt import params as gait_params
from gaitopt.cli import main
from gaitopt.definition.robot import robot_from_file
from tests.report.conftest import gaitopt_command, headless_env, need_module

BIG = Path(__file__).resolve().parents[2] / "examples" / "robots" / "kid_big.toml"

OWN_TOML = """
[[configuration]]
name = "own"
budget_trials = 4
optimizer = {{ method = "random" }}
protocol = {{ episodes = 1, top_k = 1, reevals = 1 }}
[configuration.trial]
d_exp_m = 0.3
time_limit_s = 4.0
[configuration.trial.robot]
file = "{file}"
"""


@pytest.fixture(scope="module")
def own_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished one-episode run of kid_big (a copy whose file a test may edit)."""
    folder = tmp_path_factory.mktemp("own")
    shutil.copy(BIG, folder)
    shutil.copy(BIG.with_suffix(".xml"), folder)
    config = folder / "own.toml"
    config.write_text(OWN_TOML.format(file=folder / BIG.name))
    db = folder / "own.sqlite"
    assert main(["experiment", str(config), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    return db


def _identity(db: Path) -> dict:
    from gaitopt.experiments.opening import open_store

    with open_store(db, read_only=True) as store:
        [info] = store.runs()
        return info.identity


def _text(page: Path) -> str:
    text = re.sub(r"<img[^>]*>|<video.*?</video>", "", page.read_text(), flags=re.S)
    return html.unescape(re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", text)))


def test_the_tables_of_a_file_robots_run_are_in_its_ranges_as_its_search_was(own_db):
    from gaitopt.experiments import config as cfg
    from gaitopt.experiments.objectives import base_gait, make_objective, start_vector
    from gaitopt.report import data as rdata
    from gaitopt.report import moves

    identity = _identity(own_db)
    config = cfg.from_identity(identity)
    robot = config.trial.robot
    assert robot.file and not robot.gait_scale().is_reference
    assert rdata.base_gait(identity) == base_gait(config) != gait_params.DEFAULTS
    scaled = {p.name: p for p in robot.parameters()}
    for row in rdata.parameter_table(identity, {}):
        assert (row.low, row.high) == (scaled[row.name].low, scaled[row.name].high)
    x = np.linspace(0.1, 0.9, len(config.parameter_set))
    assert rdata._physical(identity, x) == make_objective(config).physical(x)
    # the moves of the search start at the run's own start vector
    start = start_vector(config)
    [move] = [m for m in moves.run_moves(identity, [start]) if m.parameter == "psi"]
    assert move.deltas == (0.0,)


def test_the_report_replays_and_films_the_best_gait_on_the_runs_robot(own_db, tmp_path):
    need_module("imageio_ffmpeg")
    out = tmp_path / "report"
    done = subprocess.run(
        gaitopt_command("report", "--db", str(own_db), "--out", str(out), "--quiet",
                        "--video-seconds", "1", "--size", "160x96", "--fps", "5"),
        capture_output=True, text=True, timeout=180, env=headless_env(),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    text = _text(out / "own.html")
    assert "replayed now it gives the same fitness" in text and "to the bit" in text
    assert "scaled to robot kid-big" in text
    psi = {p.name: p for p in robot_from_file(str(BIG)).parameters()}["psi"]
    assert f"psi [{psi.low:.4g}, {psi.high:.4g}] Hz {psi.default:.4g}" in text
    assert list((out / "own").glob("*.mp4"))


def test_a_report_after_the_robots_file_changed_says_so_and_writes_the_rest(own_db, tmp_path):
    toml = own_db.parent / BIG.name
    original = toml.read_text()
    toml.write_text(original + "\n# edited\n")
    try:
        out = tmp_path / "report"
        args = ["report", "--db", str(own_db), "--out", str(out), "--no-video", "--quiet"]
        assert main(args) == 0
    finally:
        toml.write_text(original)
    text = _text(out / "own.html")
    assert "not replayed, filmed or tabled" in text and "changed since this run was stored" in text
    assert "Fitness during the search (Fig. 5)" in text
