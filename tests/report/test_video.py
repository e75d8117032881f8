"""gaitopt walk --video and --viewer, run as a user runs them (offscreen, no display)."""

from __future__ import annotations

import json
import subprocess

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
    from gaitopt.report.overlay import Overlay, outcome_lines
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
    # the banner's white letters, drawn as the film draws them, lie bright in the last
    # frame and not in one of the walk
    outcome = TrialOutcome(**{k: v for k, v in filmed.items() if k not in ("params", "video")})
    lines = outcome_lines(outcome, d_exp_m=0.12, cut=False)
    assert lines[0].startswith("REACHED") and f"{outcome.fitness:.3f}" in lines[1]
    expected = Overlay(180).draw(np.zeros((180, 320, 3), dtype=np.uint8), [], banner=lines)
    letters = expected.min(axis=2) > 250
    assert letters.sum() > 200

    def lit(frame):
        return float((frame.min(axis=2)[letters] > 200).mean())

    assert lit(frames[-1]) > 0.8
    assert lit(frames[walked // 2]) < 0.3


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
