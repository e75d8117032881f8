"""gaitopt walk --video and --viewer, run as a user runs them (offscreen, no display)."""

from __future__ import annotations

import subprocess

import numpy as np

from tests.report.conftest import gaitopt_command, headless_env, need_module


def test_walk_video_renders_frames_that_change(tmp_path):
    need_module("imageio_ffmpeg")
    import imageio_ffmpeg

    out = tmp_path / "walk.mp4"
    result = subprocess.run(
        gaitopt_command(
            "walk",
            "--video",
            str(out),
            "--video-seconds",
            "2",
            "--size",
            "160x96",
            "--fps",
            "10",
            "--no-disturbances",
        ),
        capture_output=True,
        text=True,
        timeout=120,
        env=headless_env(),
    )
    assert result.returncode == 0, result.stderr
    printed = int(result.stdout.split("video: ")[1].split("(")[1].split(" frames")[0])
    assert printed in (20, 21)  # one frame every 0.1 s of the 2 s, both ends included
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = reader.__next__()
    assert meta["size"] == (160, 96)
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(96, 160, 3) for f in reader]
    assert len(frames) == printed
    assert all(f.std() > 5 for f in frames)  # not blank
    # the robot moves and the overlay's clock runs: consecutive frames differ
    changes = [
        np.abs(a.astype(int) - b).mean() for a, b in zip(frames[:-1], frames[1:], strict=True)
    ]
    assert min(changes) > 0.05
    assert np.abs(frames[0].astype(int) - frames[-1]).mean() > 1.0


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
