"""gaitopt walk --video and --viewer, run as a user runs them (offscreen, no display)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from tests.report.conftest import gaitopt_command, headless_env, need_module


def _frames(path, width, height):
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    assert meta["size"] == (width, height)
    return [np.frombuffer(f, dtype=np.uint8).reshape(height, width, 3) for f in reader]


def _walk_json(*args):
    result = subprocess.run(
        gaitopt_command("walk", "--json", *args),
        capture_output=True,
        text=True,
        timeout=120,
        env=headless_env(),
    )
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_walk_video_walks_then_closes_on_the_outcome(tmp_path):
    """The frames change while the robot walks; the last ones say how the trial ended;
    filming does not change the trial."""
    need_module("imageio_ffmpeg")
    from gaitopt.report.overlay import outcome_lines
    from gaitopt.report.video import VideoSettings
    from gaitopt.sim.trial import TrialOutcome

    out = tmp_path / "walk.mp4"
    trial = ("--d-exp", "0.12", "--time-limit", "6", "--no-disturbances")
    filmed = _walk_json(
        "--video", str(out), "--size", "320x180", "--fps", "10", "--set", "psi=1.7", *trial
    )
    plain = _walk_json("--set", "psi=1.7", *trial)
    for key in ("reason", "distance_m", "time_s", "fitness"):
        assert filmed[key] == plain[key], key  # the film is of the very trial
    assert filmed["reason"] == "reached"
    frames = _frames(out, 320, 180)
    walked = int(filmed["time_s"] * 10 + 1e-9) + 1  # a frame every 0.1 s, both ends
    after = 1 + round(VideoSettings().after_end_s * 10)  # the end itself, then 1 s more
    assert len(frames) == filmed["video"]["frames"]
    assert len(frames) in (walked + after, walked + after + 1)
    assert all(f.std() > 5 for f in frames)  # not blank
    changes = [
        np.abs(a.astype(int) - b).mean()
        for a, b in zip(frames[: walked - 1], frames[1:walked], strict=True)
    ]
    assert min(changes) > 0.05  # the robot moves and the clock runs
    # the end card: a dark box in the last frame that no frame of the walk has
    outcome = TrialOutcome(**{k: v for k, v in filmed.items() if k not in ("params", "video")})
    lines = outcome_lines(outcome, d_exp_m=0.12, cut=False)
    assert lines[0].startswith("REACHED") and f"{outcome.fitness:.3f}" in lines[2]

    def dark(frame):
        return float((frame.max(axis=2) < 45).mean())

    assert dark(frames[-1]) > dark(frames[walked // 2]) + 0.05


def test_walk_of_a_stored_run_replays_it(tiny_db):
    result = subprocess.run(
        gaitopt_command("walk", "--db", str(tiny_db), "--run", "pgrl-pr", "--episode", "1"),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    stored = result.stderr.split("stored fitness ")[1].split(")")[0]
    assert f"fitness {stored}" in result.stdout  # the replay is the stored trial


def test_bad_video_and_viewer_requests_exit_2_with_one_line(tiny_db, tmp_path):
    env = headless_env()
    cases = [
        ("walk", "--viewer"),
        ("walk", "--video", str(tmp_path / "x.mp4"), "--size", "641x360"),
        ("walk", "--video", str(tmp_path / "x.mp4"), "--viewer"),
        ("walk", "--db", str(tiny_db), "--run", "nope"),
        ("walk", "--db", str(tiny_db), "--run", "pgrl-pr", "--set", "psi=1.7"),
        ("walk", "--episode", "1"),
        ("report", "--db", str(tmp_path / "missing.sqlite")),
    ]
    for args in cases:
        result = subprocess.run(
            gaitopt_command(*args), capture_output=True, text=True, timeout=60, env=env
        )
        assert result.returncode == 2, (args, result.stderr)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("gaitopt: error:"), (args, lines)
    viewer = subprocess.run(
        gaitopt_command("walk", "--viewer"), capture_output=True, text=True, timeout=60, env=env
    )
    assert "needs a display" in viewer.stderr


def test_viewer_runs_the_trial_on_a_virtual_display():
    import shutil

    from tests.report.conftest import need

    xvfb = shutil.which("xvfb-run")
    need("xvfb-run", xvfb is not None)
    env = {k: v for k, v in headless_env().items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    result = subprocess.run(
        [xvfb, "-a", "-s", "-screen 0 1280x720x24"]
        + gaitopt_command("walk", "--viewer", "--d-exp", "0.3", "--time-limit", "6"),
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.startswith("reached: 0.30 m")


def _probe(*args: str) -> dict:
    """Run tests/report/film_probe.py in a process of its own (MuJoCo picks its OpenGL
    at its first import, which this process may have done without EGL)."""
    need_module("imageio_ffmpeg")
    from pathlib import Path

    probe = Path(__file__).with_name("film_probe.py")
    result = subprocess.run(
        [sys.executable, str(probe), *args],
        capture_output=True,
        text=True,
        timeout=300,
        env=headless_env(),
    )
    assert result.returncode == 0, result.stderr[-2000:]
    return json.loads(result.stdout)


def test_the_film_of_a_fall_ends_at_rest_with_the_card_beside_the_robot(tmp_path):
    """After a fall the film goes on until the robot lies still, then shows it at rest
    for after_end_s; the end card never covers the robot's box on screen."""
    path = tmp_path / "fall.mp4"
    made = _probe("fall", str(path))
    frames = _frames(path, 480, 270)
    assert made["reason"] == "fell"
    ends = made["end_frames"]
    assert len(frames) == made["frames"] and len(ends) <= len(frames)
    assert ends[0][0] == made["time_s"]
    after_s, fps = made["after_end_s"], made["fps"]
    last_second = [e for e in ends if e[0] >= ends[-1][0] - after_s + 1e-9]
    assert len(last_second) >= after_s * fps - 1
    for _, card, robot in ends:
        assert robot is not None
        assert not (
            card[0] < robot[2] and robot[0] < card[2] and card[1] < robot[3] and robot[1] < card[3]
        ), (card, robot)
    # at rest: the robot's box moves by less than a pixel over the last second
    boxes = np.array([robot for _, _, robot in last_second])
    assert np.ptp(boxes, axis=0).max() < 1.0
    # the card is drawn where it is said to be: dark there in the last frame
    x0, y0, x1, y1 = ends[-1][1]
    inside = frames[-1][y0 + 2 : y1 - 2, x0 + 2 : x1 - 2].astype(int)
    walking = frames[len(frames) // 3][y0 + 2 : y1 - 2, x0 + 2 : x1 - 2].astype(int)
    assert np.median(inside) < 0.5 * np.median(walking)


def test_the_robot_box_holds_every_pixel_of_the_robot():
    """The box the card and the labels keep clear of, against MuJoCo's own
    segmentation of a frame: every robot pixel lies inside it."""
    found = _probe("box")
    box, (x_min, y_min, x_max, y_max), count = found["box"], found["pixels"], found["count"]
    assert count > 500  # the robot is in the picture
    # pixel i covers [i, i + 1): within a pixel of the box, at every edge
    assert box[0] - 1 <= x_min and x_max <= box[2] and box[1] - 1 <= y_min and y_max <= box[3]
    drawn = (x_max - x_min) * (y_max - y_min)
    assert (box[2] - box[0]) * (box[3] - box[1]) < 4 * drawn  # and not much more


def test_walk_episode_counts_from_1_as_docs_report_says(tiny_db, capsys):
    from pathlib import Path

    from gaitopt.cli import main

    doc = (Path(__file__).parents[2] / "docs" / "report.md").read_text()
    assert "`--episode N` takes the best gait of one episode,\nnumbered from 1" in doc
    assert main(["walk", "--db", str(tiny_db), "--run", "pgrl-pr", "--episode", "0"]) == 2
    assert "--episode: must be in [1," in capsys.readouterr().err
