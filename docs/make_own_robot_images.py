"""Make the film frames of the two example robots that docs/own-robot.md shows.

    python docs/make_own_robot_images.py  # docs/img/own-robot-kid-big.png, -kid-offset.png

What it runs, as a user would: ``gaitopt walk --robot FILE --video`` (the hand-tuned
gait scaled to the robot, seed 0, 1.5 m, 10 s at most), and keeps a frame from the
middle of the walk beside the film's last frame. Needs the report's extra (docs/report.md,
Install); about a minute on two cores. Work files go to a temporary folder.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs" / "img"
ROBOTS = ROOT / "examples" / "robots"


def frame_pair(name: str, work: Path, env: dict[str, str]) -> Path:
    import imageio_ffmpeg
    from PIL import Image

    mp4 = work / f"{name}.mp4"
    args = ["walk", "--robot", str(ROBOTS / f"{name}.toml"), "--d-exp", "1.5", "--video", str(mp4)]
    args += ["--video-seconds", "10", "--size", "480x270", "--fps", "10"]
    print("$ gaitopt " + " ".join(args), flush=True)
    subprocess.run([sys.executable, "-m", "gaitopt.cli", *args], check=True, env=env)
    reader = imageio_ffmpeg.read_frames(str(mp4))
    width, height = next(reader)["size"]
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(height, width, 3) for f in reader]
    gap = np.full((height, 6, 3), 255, dtype=np.uint8)
    still = np.concatenate([frames[len(frames) // 2], gap, frames[-1]], axis=1)
    out = IMG / f"own-robot-{name.replace('_', '-')}.png"
    Image.fromarray(still).save(out, optimize=True)
    return out


def main() -> int:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.setdefault("MUJOCO_GL", "egl")
    env.setdefault("PYOPENGL_PLATFORM", env["MUJOCO_GL"])
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("kid_big", "kid_offset"):
            print(frame_pair(name, Path(tmp), env))
    return 0


if __name__ == "__main__":
    sys.exit(main())
