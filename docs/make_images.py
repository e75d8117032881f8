"""Make the film still and the report screenshot that docs/report.md shows.

    python docs/make_images.py            # writes docs/img/film-still.png, report-page.png

What it runs, as a user would: ``gaitopt walk --video`` (the hand-tuned gait, seed 0,
the whole trial at the report's video size), then a small two-configuration
experiment, ``gaitopt report`` on it and a headless Chromium screenshot of its page.
Needs the report's extra and system packages (docs/report.md, Install); takes a few
minutes on two cores. Work files go to a temporary folder.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs" / "img"

EXPERIMENT = """
description = "docs: PGRL with and without the phase reset, 1 m trials"

[defaults]
budget_trials = 6
parameters = { set = "P1" }
start = "hand-tuned"
optimizer = { method = "pgrl", preset = "pgrl" }
trial = { d_exp_m = 1.0, time_limit_s = 20.0 }
protocol = { episodes = 2, top_k = 2, reevals = 2 }

[[configuration]]
name = "pgrl-pr"
description = "phase reset on"

[[configuration]]
name = "pgrl-nopr"
description = "phase reset off"
trial = { phase_reset = false }
"""


def gaitopt(*args: str, env: dict[str, str]) -> None:
    command = [sys.executable, "-m", "gaitopt.cli", *args]
    print("$ gaitopt " + " ".join(args), flush=True)
    subprocess.run(command, check=True, env=env)


def film_still(work: Path, env: dict[str, str]) -> Path:
    """A frame from the middle of the walk beside the film's last frame."""
    import imageio_ffmpeg
    from PIL import Image

    mp4 = work / "walk.mp4"
    gaitopt("walk", "--video", str(mp4), "--size", "480x270", "--fps", "15", env=env)
    reader = imageio_ffmpeg.read_frames(str(mp4))
    width, height = next(reader)["size"]
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(height, width, 3) for f in reader]
    gap = np.full((height, 6, 3), 255, dtype=np.uint8)
    still = np.concatenate([frames[len(frames) // 2], gap, frames[-1]], axis=1)
    out = IMG / "film-still.png"
    Image.fromarray(still).save(out)
    return out


def report_page(work: Path, env: dict[str, str]) -> Path:
    """The top of the report page of a small experiment, as Chromium shows it."""
    from PIL import Image

    config = work / "docs-small.toml"
    config.write_text(EXPERIMENT)
    db = work / "small.sqlite"
    gaitopt("experiment", str(config), "--db", str(db), "--workers", "1", "--quiet", env=env)
    gaitopt("report", "--db", str(db), "--out", str(work / "report"), "--quiet", env=env)
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        raise SystemExit("chromium is not installed (.ci/install-system-packages.sh)")
    shot = work / "page.png"
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                browser,
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--no-first-run",
                f"--user-data-dir={profile}",
                "--virtual-time-budget=10000",
                "--hide-scrollbars",
                "--window-size=1150,1700",
                f"--screenshot={shot}",
                (work / "report" / "docs-small.html").as_uri(),
            ],
            check=True,
            capture_output=True,
        )
    out = IMG / "report-page.png"
    Image.open(shot).convert("RGB").save(out, optimize=True)
    return out


def main() -> int:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.setdefault("MUJOCO_GL", "egl")
    env.setdefault("PYOPENGL_PLATFORM", env["MUJOCO_GL"])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "src"), env.get("PYTHONPATH")]))
    IMG.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for made in (film_still(work, env), report_page(work, env)):
            print(made)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
