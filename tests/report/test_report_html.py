"""gaitopt report, opened in headless Chromium as a reader opens it."""

from __future__ import annotations

import re
import sqlite3
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from tests.report.conftest import chromium, gaitopt_command, headless_env, need_module

# Sets the title to "images N/M" once the page has loaded: N images decoded of M.
_COUNT_IMAGES = """
<script>
window.addEventListener("load", () => {
  const all = Array.from(document.images);
  const ok = all.filter((i) => i.complete && i.naturalWidth > 0);
  document.title = "images " + ok.length + "/" + all.length;
});
</script>
"""


def _chromium(page: Path, *args: str) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory() as profile:
        return subprocess.run(
            [
                chromium(),
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
                f"--user-data-dir={profile}",
                "--virtual-time-budget=10000",
                *args,
                page.as_uri(),
            ],
            capture_output=True,
            text=True,
            timeout=90,
        )


def _report(db: Path, out: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        gaitopt_command(
            "report",
            "--db",
            str(db),
            "--out",
            str(out),
            "--video-seconds",
            "1",
            "--size",
            "160x96",
            "--fps",
            "10",
            "--quiet",
        ),
        capture_output=True,
        text=True,
        timeout=180,
        env=headless_env(),
    )


def test_report_page_loads_every_image_and_is_not_blank(tiny_db, tmp_path):
    need_module("matplotlib")
    need_module("imageio_ffmpeg")
    out = tmp_path / "report"
    result = _report(tiny_db, out)
    assert result.returncode == 0, result.stderr
    page = out / "tiny.html"
    assert result.stdout.strip().splitlines() == [str(page)]
    text = page.read_text()
    assert "gives the same fitness" in text  # the stored trial replays to the bit
    for needed in (
        "Pairwise comparison",
        "Episodes as the unit",
        "Table II",
        "Fig. 1",
        "Fig. 5",
        "<video",
        "pgrl-nopr",
    ):
        assert needed in text
    n_img = text.count("<img ")
    assert n_img == 1 + 1 + 1 + 2  # box plot, filmstrip, Fig. 1, Fig. 5 of both runs
    assert 'src="data:image/png;base64,' in text and "data:video/mp4;base64," in text
    pngs = sorted(p.name for p in (out / "tiny").glob("*.png"))
    posters = [p for p in pngs if p.endswith("-poster.png")]
    assert "boxplot.png" in pngs and "fig1-phase-reset.png" in pngs
    assert len(posters) == 1 and len(pngs) == n_img + 1  # and the video's poster frame
    assert 'poster="data:image/png;base64,' in text

    probe = tmp_path / "probe.html"
    probe.write_text(text.replace("</body>", _COUNT_IMAGES + "</body>"))
    dom = _chromium(probe, "--dump-dom")
    assert dom.returncode == 0, dom.stderr[-2000:]
    title = re.search(r"<title>(.*?)</title>", dom.stdout)
    assert title is not None and title.group(1) == f"images {n_img}/{n_img}", dom.stdout[:300]

    shot = tmp_path / "shot.png"
    taken = _chromium(page, f"--screenshot={shot}", "--window-size=1280,2400", "--hide-scrollbars")
    assert taken.returncode == 0 and shot.is_file(), taken.stderr[-2000:]
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert pixels.shape == (2400, 1280)
    assert pixels.std() > 20  # text, tables and figures, not an empty page
    dark = (pixels < 128).mean()
    assert 0.01 < dark < 0.6


def test_report_is_updated_after_more_trials(tiny_db, tmp_path):
    """Extend the experiment by an episode: the second report shows the new trials."""
    need_module("matplotlib")
    from gaitopt.cli import main

    db = tmp_path / "more.sqlite"
    with sqlite3.connect(tiny_db) as src, sqlite3.connect(db) as dst:
        src.backup(dst)
    out = tmp_path / "report"
    assert _report(db, out).returncode == 0
    before = (out / "tiny.html").read_text()
    assert "<td>1/1</td><td>4</td><td>4/4</td>" in before  # episodes, search, re-evaluations
    config = tiny_db.parent / "tiny.toml"
    assert (
        main(
            [
                "experiment",
                str(config),
                "--db",
                str(db),
                "--episodes",
                "2",
                "--quiet",
                "--workers",
                "1",
            ]
        )
        == 0
    )
    assert _report(db, out).returncode == 0
    after = (out / "tiny.html").read_text()
    assert "<td>2/2</td><td>8</td><td>8/8</td>" in after
