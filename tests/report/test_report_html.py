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


def _notes_match_the_data(page_text: str, db: Path) -> None:
    """The page's notes say what its data are: E, the notches, the running best."""
    import math

    from gaitopt.experiments.opening import open_store
    from gaitopt.report import box_figure, data, figures

    with open_store(db, create=False) as store:
        [experiment] = data.load_experiments(store)
    runs = experiment.runs
    # notches: a box is listed as drawn without one exactly when its notch leaves the box
    no_notch = (
        page_text.split("Drawn without a notch")[1].split("</p>")[0]
        if ("Drawn without a notch" in page_text)
        else ""
    )
    for r, box in zip(runs, box_figure.box_layout(experiment).boxes, strict=True):
        listed = f"{r.label} (n = {box.values.size})" in no_notch
        assert listed == (box.values.size > 0 and not figures.notch_fits(box.values)), r.label
    # the episode-level test: shown only with >= 2 episodes per configuration
    episodes = {len(data.episode_medians(r)) for r in runs}
    if min(episodes) < 2:
        assert "Not shown: the test with the episode as the unit needs at least 2" in page_text
        assert "episodes A / B" not in page_text
        assert "the fairer test" not in page_text
    else:
        [e] = episodes
        assert "episodes A / B" in page_text
        assert f"E = {e} episodes in each configuration" in page_text
        floor = 2 / math.comb(2 * e, e)
        assert f"smallest for any pair here: {floor:.2g}" in page_text
        assert ("no pair can reach p" in page_text) == (floor >= 0.05)
    assert "E = 5" not in page_text or episodes == {5}
    # Fig. 5: where the running best falls, computed from the trials drawn
    falling = [r.label for r in runs if figures.running_best_falls(r)]
    if falling:
        assert f"It falls in: {', '.join(falling)}." in page_text
    else:
        assert "In these runs it never does" in page_text
    # numbering from 1 for what a person reads
    assert "from episode 0" not in page_text and ">episode 0<" not in page_text


def _dom(page: Path, tmp_path: Path) -> str:
    """The page as headless Chromium parsed it, once it has loaded."""
    probe = tmp_path / f"probe-{page.stem}.html"
    probe.write_text(page.read_text().replace("</body>", _COUNT_IMAGES + "</body>"))
    dom = _chromium(probe, "--dump-dom")
    assert dom.returncode == 0, dom.stderr[-2000:]
    return dom.stdout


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

    dom = _dom(page, tmp_path)
    title = re.search(r"<title>(.*?)</title>", dom)
    assert title is not None and title.group(1) == f"images {n_img}/{n_img}", dom[:300]
    _notes_match_the_data(dom, tiny_db)  # one episode per configuration
    index = (out / "index.html").read_text()
    assert 'href="tiny.html"' in index and "PGRL with and without the phase reset" in index
    assert "2 runs, 2/2 episodes done, trials from 20" in index  # the runs and their dates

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
    need_module("imageio_ffmpeg")
    chromium()
    _notes_match_the_data(_dom(out / "tiny.html", tmp_path), db)  # now two episodes each


def test_a_running_experiment_before_its_first_reevaluation_has_no_box_plot(tiny_db, tmp_path):
    """Mid-search (trials stored, nothing re-evaluated): the page says so, and a box plot
    left by an earlier report is removed rather than shown with stale data."""
    need_module("matplotlib")
    db = tmp_path / "running.sqlite"
    with sqlite3.connect(tiny_db) as src, sqlite3.connect(db) as dst:
        src.backup(dst)
    with sqlite3.connect(db) as conn:  # the store as the engine leaves it mid-search
        conn.execute("DELETE FROM trials WHERE phase = 'reeval'")
        conn.execute("DELETE FROM individuals")
        conn.execute("UPDATE episodes SET status = 'running'")
    out = tmp_path / "report"
    stale = out / "tiny" / "boxplot.png"
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"an earlier report's plot")
    result = subprocess.run(
        gaitopt_command("report", "--db", str(db), "--out", str(out), "--no-video", "--quiet"),
        capture_output=True,
        text=True,
        timeout=180,
        env=headless_env(),
    )
    assert result.returncode == 0, result.stderr
    text = (out / "tiny.html").read_text()
    assert "No box plots yet" in text
    assert "boxplot.png" not in text
    assert not stale.exists()
    assert sorted(p.name for p in (out / "tiny").glob("fig5-*.png")) == [
        "fig5-pgrl-nopr.png",
        "fig5-pgrl-pr.png",
    ]


def test_the_optimisers_own_recommendations_appear_once_re_evaluated(tiny_db, tmp_path):
    """Before ``gaitopt reevaluate`` the page has no such table; after it, a row per run
    and n, with the episodes' values as the store holds them."""
    need_module("matplotlib")
    from gaitopt.cli import main
    from gaitopt.experiments import reevaluate
    from gaitopt.experiments.opening import open_store
    from gaitopt.report import team

    db = tmp_path / "rec.sqlite"
    with sqlite3.connect(tiny_db) as src, sqlite3.connect(db) as dst:
        src.backup(dst)
    out = tmp_path / "report"
    report = gaitopt_command("report", "--db", str(db), "--out", str(out), "--no-video", "--quiet")

    def page() -> str:
        result = subprocess.run(
            report, capture_output=True, text=True, timeout=180, env=headless_env()
        )
        assert result.returncode == 0, result.stderr
        return (out / "tiny.html").read_text()

    heading = "own recommendation, re-evaluated"
    assert heading not in page()
    argv = ["reevaluate", "--db", str(db), "--run", "pgrl-pr", "--at", "2", "4", "--quiet"]
    assert main(argv) == 0
    text = page()
    table = text.split(heading)[1].split("</table>")[0]
    cells = [
        re.findall(r"<td[^>]*>(.*?)</td>", row) for row in re.findall(r"<tr>(.*?)</tr>", table)
    ]
    rows = [c for c in cells if c]  # the header row has <th> cells only
    assert [c[1:4] for c in rows] == [
        ["<code>pgrl-pr</code>", "2", "1"],
        ["<code>pgrl-pr</code>", "4", "1"],
    ]
    with open_store(db, read_only=True) as store:
        found = reevaluate.reevaluated(store, "pgrl-pr", reevaluate.RECOMMENDED, 4)
    [value] = team.episode_values(reevaluate.RECOMMENDED, found)
    assert rows[1][4].startswith(f"{value:.3f} [")
    assert rows[1][5] == f"{sum(f.fell for f in found)} of {len(found)}"
