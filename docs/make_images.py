"""Make the film still and the report screenshots that docs/report.md shows.

    python docs/make_images.py                     # every image below
    python docs/make_images.py report-page.png     # only the named ones

- ``film-still.png``: ``gaitopt walk --video`` (the hand-tuned gait, seed 0, the
  whole trial at the report's video size); a frame from the middle of the walk beside
  the film's last frame.
- ``report-page.png``: a small two-configuration experiment (2 episodes each),
  ``gaitopt report --no-video`` on it, and the first screen (1280x800) of its page as
  headless Chromium shows it.
- ``report-page-full.png``: the same screen of a full-size experiment's page: a store
  that imports docs/data/study/fig2.jsonl.xz (``gaitopt import``), then ``gaitopt
  report --no-video``, which replays one stored trial and walks no new ones.
- ``reproduction-page.png``: the first screen of docs/reproduction.md rendered to HTML
  (needs the Python package ``markdown``).

Needs the report's extra and system packages (docs/report.md, Install) and Debian's
chromium for the screenshots; the film takes a few minutes on two cores. ``gaitopt``
runs in a temporary folder with its default store (runs/gaitopt.sqlite), so the pages
name that store as a user's would. docs/make_all_images.py runs this script and
records what drew each image.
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
SCREEN = (1280, 800)
"""The first screen of a page, in CSS pixels (width, height)."""
FULL_ARCHIVE = ROOT / "docs" / "data" / "study" / "fig2.jsonl.xz"
REPRODUCTION_PAGE = ROOT / "docs" / "reproduction.md"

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


def gaitopt(*args: str, env: dict[str, str], cwd: Path) -> None:
    command = [sys.executable, "-m", "gaitopt.cli", *args]
    print("$ gaitopt " + " ".join(args), flush=True)
    subprocess.run(command, check=True, env=env, cwd=cwd)


def screenshot(page: Path, out: Path, size: tuple[int, int] = SCREEN) -> Path:
    """The first screen of the HTML file ``page`` (``size``: width, height in CSS
    pixels) as headless Chromium shows it, written to ``out`` as an RGB PNG."""
    from PIL import Image

    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        raise SystemExit("chromium is not installed (.ci/install-system-packages.sh)")
    width, height = size
    with tempfile.TemporaryDirectory() as profile:
        shot = Path(profile) / "shot.png"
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
                f"--window-size={width},{height}",
                f"--screenshot={shot}",
                page.as_uri(),
            ],
            check=True,
            capture_output=True,
        )
        Image.open(shot).convert("RGB").save(out, optimize=True)
    return out


def film_still(work: Path, env: dict[str, str]) -> Path:
    """A frame from the middle of the walk beside the film's last frame."""
    import imageio_ffmpeg
    from PIL import Image

    mp4 = work / "walk.mp4"
    gaitopt("walk", "--video", str(mp4), "--size", "480x270", "--fps", "15", env=env, cwd=work)
    reader = imageio_ffmpeg.read_frames(str(mp4))
    width, height = next(reader)["size"]
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(height, width, 3) for f in reader]
    gap = np.full((height, 6, 3), 255, dtype=np.uint8)
    still = np.concatenate([frames[len(frames) // 2], gap, frames[-1]], axis=1)
    out = IMG / "film-still.png"
    Image.fromarray(still).save(out, optimize=True)
    return out


def report_page(work: Path, env: dict[str, str]) -> Path:
    """The first screen of the report page of a small experiment."""
    (work / "docs-small.toml").write_text(EXPERIMENT)
    gaitopt("experiment", "docs-small.toml", "--workers", "1", "--quiet", env=env, cwd=work)
    gaitopt("report", "--no-video", "--quiet", env=env, cwd=work)
    return screenshot(work / "report" / "docs-small.html", IMG / "report-page.png")


def report_page_full(work: Path, env: dict[str, str]) -> Path:
    """The first screen of the report page of the study's Fig. 2, from its archive."""
    gaitopt("import", str(FULL_ARCHIVE), env=env, cwd=work)
    gaitopt("report", "--no-video", "--quiet", env=env, cwd=work)
    return screenshot(work / "report" / "fig2.html", IMG / "report-page-full.png")


PAGE_STYLE = """
body { font-family: sans-serif; max-width: 980px; margin: 2em auto; padding: 0 1em;
       line-height: 1.45; color: #1f2328; }
code, pre { background: #f6f8fa; font-size: 85%; }
pre { padding: 0.8em; overflow: auto; }
table { border-collapse: collapse; } td, th { border: 1px solid #d0d7de; padding: 3px 8px; }
img { max-width: 100%; }
"""


def reproduction_page(work: Path, env: dict[str, str]) -> Path:
    """The first screen of docs/reproduction.md, rendered to HTML beside docs/."""
    try:
        import markdown
    except ImportError:
        raise SystemExit("reproduction-page.png needs the Python package markdown") from None
    body = markdown.markdown(REPRODUCTION_PAGE.read_text(), extensions=["tables", "fenced_code"])
    page = work / "reproduction.html"
    base = REPRODUCTION_PAGE.parent.as_uri() + "/"
    page.write_text(
        f'<!doctype html><html><head><meta charset="utf-8"><base href="{base}">'
        f"<style>{PAGE_STYLE}</style></head><body>{body}</body></html>"
    )
    return screenshot(page, IMG / "reproduction-page.png")


IMAGES = {
    "film-still.png": film_still,
    "report-page.png": report_page,
    "report-page-full.png": report_page_full,
    "reproduction-page.png": reproduction_page,
}
"""Each image this script draws (under docs/img/), and the function that draws it."""


def main(argv: list[str]) -> int:
    names = argv or list(IMAGES)
    unknown = [name for name in names if name not in IMAGES]
    if unknown:
        print(f"make_images.py: unknown image {unknown[0]} (one of {', '.join(IMAGES)})")
        return 2
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.setdefault("MUJOCO_GL", "egl")
    env.setdefault("PYOPENGL_PLATFORM", env["MUJOCO_GL"])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "src"), env.get("PYTHONPATH")]))
    IMG.mkdir(parents=True, exist_ok=True)
    for name in names:
        with tempfile.TemporaryDirectory() as tmp:
            print(IMAGES[name](Path(tmp), env), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
