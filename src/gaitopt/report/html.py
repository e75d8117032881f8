"""``gaitopt report``: one self-contained HTML page per experiment, plus its PNGs.

For every experiment in the store (the runs of one configuration file) the page
holds, in this order: the runs with their progress and how long they took; the
notched box plot with its summary table and the pairwise U tests; the best gait
(its video, a filmstrip of it, Table II and Fig. 1 drawn from it); Fig. 5 for every
run; the configurations as stored. Images and the video are embedded as data
URIs, so the page is one file to mail or archive; the same PNGs and the MP4 also
lie in ``OUT/<experiment>/``.

Everything is drawn anew on every call, so re-running after more trials updates
the pages; only the video is reused when its gait, seed and settings are the same
(it is named by their hash).
"""

from __future__ import annotations

import base64
import hashlib
import html
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt.experiments.protocol import summarize
from gaitopt.experiments.store import Store
from gaitopt.report import data as rdata
from gaitopt.report import stats
from gaitopt.report.video import VideoSettings

Progress = Callable[[str], None]


@dataclass(frozen=True)
class ReportSettings:
    """What ``gaitopt report`` makes.

    Attributes:
        video: how the best gait is filmed; None: no video.
        phase_seconds: simulated seconds of the two Fig. 1 trials.
        embed: embed images and video in the page (data URIs) rather than link them.
    """

    video: VideoSettings | None = VideoSettings(max_seconds=15.0)
    phase_seconds: float = 8.0
    embed: bool = True


@dataclass(frozen=True)
class Page:
    """One written page: its experiment and the files made for it."""

    experiment: str
    path: Path
    images: tuple[Path, ...]
    video: Path | None


_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 1.5em auto;
       padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.8em;
     border-bottom: 1px solid #ccc; } h3 { font-size: 1.0em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.6em 0; }
th, td { border: 1px solid #ccc; padding: 2px 7px; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
img { max-width: 100%; border: 1px solid #eee; } video { max-width: 100%; }
.note { color: #555; font-size: 0.85em; } .sig { font-weight: bold; }
pre { background: #f7f7f7; padding: 0.6em; font-size: 0.8em; overflow-x: auto; }
"""


def _e(value: Any) -> str:
    return html.escape(str(value))


def _num(value: float | None, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}f}"


def _duration(seconds: float | None) -> str:
    if seconds is None:
        return "–"
    seconds = max(0.0, seconds)
    h, rest = divmod(int(round(seconds)), 3600)
    m, s = divmod(rest, 60)
    return f"{h} h {m:02d} min" if h else (f"{m} min {s:02d} s" if m else f"{s} s")


def _table(header: list[str], rows: list[list[str]], left: int = 1) -> str:
    """An HTML table; the first ``left`` columns are left-aligned; cells are HTML already."""
    head = "".join(
        f'<th class="l">{_e(h)}</th>' if i < left else f"<th>{_e(h)}</th>"
        for i, h in enumerate(header)
    )
    body = "".join(
        "<tr>"
        + "".join(
            f'<td class="l">{c}</td>' if i < left else f"<td>{c}</td>" for i, c in enumerate(r)
        )
        + "</tr>"
        for r in rows
    )
    return f"<table><tr>{head}</tr>{body}</table>"


def _data_uri(path: Path, mime: str) -> str:
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _img(path: Path, alt: str, embed: bool, page_dir: Path) -> str:
    src = _data_uri(path, "image/png") if embed else path.relative_to(page_dir).as_posix()
    return f'<p><img src="{src}" alt="{_e(alt)}"></p>'


def _slug(name: str) -> str:
    keep = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)
    return keep.strip("._") or "run"


def _symbol_html(symbol: str) -> str:
    head, sep, tail = symbol.partition("_")
    if sep:
        return f"{_e(head)}<sub>{_e(tail)}</sub>"
    head, sep, tail = symbol.partition("^")
    return f"{_e(head)}<sup>{_e(tail)}</sup>" if sep else _e(symbol)


# --- sections ------------------------------------------------------------------------------


def _runs_section(experiment: rdata.Experiment) -> str:
    rows = []
    for r in experiment.runs:
        reference = r.identity.get("optimizer", {}).get("method") == "reference"
        protocol = r.identity.get("protocol", {})
        planned = r.episodes_planned * protocol.get("top_k", 0) * protocol.get("reevals", 0)
        rows.append(
            [
                _e(r.label),
                f"<code>{_e(r.name)}</code>",
                f"{r.episodes_done}/{r.episodes_planned}",
                "–" if reference else f"{r.n_search}",
                f"{len(r.reevals)}/{planned}",
                _duration(r.elapsed_s),
                _duration(r.trial_seconds),
                _e(r.first_utc or "–"),
                _e(r.last_utc or "–"),
            ]
        )
    total_trials = sum(r.trial_seconds for r in experiment.runs)
    return (
        "<h2>Runs and how long they took</h2>"
        + _table(
            [
                "configuration",
                "run",
                "episodes done",
                "search trials",
                "re-evaluations",
                "wall time",
                "trial time",
                "first trial (UTC)",
                "last trial (UTC)",
            ],
            rows,
            left=2,
        )
        + '<p class="note">Wall time: from the start of a run\'s first trial to the end of '
        "its last, pauses included. Trial time: the trials' own durations added up over all "
        f"workers ({_duration(total_trials)} for the whole experiment).</p>"
    )


def _box_section(experiment: rdata.Experiment, image: str) -> str:
    rows = []
    for r in experiment.runs:
        s = summarize(r.reeval_fitness)
        if s is None:
            rows.append([_e(r.label), "0"] + ["–"] * 7)
            continue
        falls = sum(1 for v in r.reeval_fitness if v < 1.0)
        rows.append(
            [
                _e(r.label),
                str(s.n),
                _num(s.median),
                _num(s.q1),
                _num(s.q3),
                f"[{_num(s.notch_low)}, {_num(s.notch_high)}]",
                _num(s.mean),
                f"{falls} ({100.0 * falls / s.n:.0f} %)",
                _num(r.result.best_mean),
            ]
        )
    summary = _table(
        [
            "configuration",
            "n",
            "median",
            "q1",
            "q3",
            "notch",
            "mean",
            "falls (f < 1)",
            "best individual (mean)",
        ],
        rows,
    )
    samples = {r.label: r.reeval_fitness for r in experiment.runs}
    tests = stats.pairwise(samples)
    if tests:
        test_table = _tests_table(tests, "n A / B") + (
            '<p class="note">Two-sided Mann-Whitney U tests of the re-evaluated fitness, '
            "normal approximation with tie and continuity correction; p (Holm): adjusted over "
            "all pairs of this figure, bold where below 0.05. P(A &gt; B): the probability that "
            "a re-evaluation of A beats one of B (ties half), 0.5 = no difference; "
            "r = 2 P(A &gt; B) − 1. These count every re-evaluation as independent; the "
            "K·R of one episode come from one search, so with few episodes the next table "
            "is the fairer one.</p>"
        )
        episodes = {r.label: rdata.episode_medians(r) for r in experiment.runs}
        episode_tests = stats.pairwise(episodes, exact=True)
        test_table += (
            "<h3>Episodes as the unit</h3>"
            + _tests_table(episode_tests, "episodes A / B")
            + '<p class="note">The same tests on one value per episode, its median '
            "re-evaluated fitness (the hand-tuned reference: groups of K·R repetitions); "
            "exact p where nothing ties. With E episodes per configuration the smallest "
            "possible two-sided p is 2 / C(2E, E) (0.0079 for E = 5), before Holm's "
            "adjustment.</p>"
        )
    else:
        test_table = '<p class="note">Pairwise tests need two configurations with values.</p>'
    return (
        "<h2>Re-evaluated fitness (box plots)</h2>"
        + image
        + '<p class="note">One notched box per configuration over its E·K·R re-evaluations '
        "(notch: median ± 1.57 IQR / √n; boxes whose notches do not overlap differ at about "
        "the 5 % level); whiskers at 1.5 IQR; every value is a dot.</p>"
        + summary
        + "<h3>Pairwise comparison</h3>"
        + test_table
    )


def _tests_table(tests: list[stats.UTest], sizes: str) -> str:
    """The pairwise U tests as a table; ``sizes``: the header of the sample sizes."""
    rows = [
        [
            _e(t.a),
            _e(t.b),
            f"{t.n_a} / {t.n_b}",
            _num(t.median_a) + " / " + _num(t.median_b),
            _num(t.u_a, 1),
            _num(t.z, 2),
            _p(t.p_value),
            _p(t.p_holm, mark=True),
            _num(t.p_a_beats_b, 2),
            _num(t.rank_biserial, 2),
        ]
        for t in tests
    ]
    header = ["A", "B", sizes, "median A / B", "U_A", "z", "p", "p (Holm)", "P(A > B)"]
    return _table([*header, "rank-biserial r"], rows, left=2)


def _p(value: float, mark: bool = False) -> str:
    text = f"{value:.2g}" if value >= 1e-4 else f"{value:.1e}"
    return f'<span class="sig">{text}</span>' if mark and value < 0.05 else text


def _parameter_section(gait: rdata.StoredGait, identity: dict[str, Any]) -> str:
    rows = []
    for row in rdata.parameter_table(identity, gait.params):
        unit = "" if row.unit == "1" else row.unit
        fmt = "{:.4g}"
        rows.append(
            [
                _symbol_html(row.symbol),
                f"<code>{_e(row.name)}</code>",
                f"[{fmt.format(row.low)}, {fmt.format(row.high)}] {_e(unit)}",
                fmt.format(row.initial),
                f'<span class="sig">{fmt.format(row.final)}</span>'
                if row.searched
                else fmt.format(row.final),
                "searched" if row.searched else "fixed",
            ]
        )
    return (
        "<h3>Table II: parameter values before and after optimisation</h3>"
        + _table(["parameter", "name", "range", "initial value", "final value", ""], rows, left=2)
        + '<p class="note">Physical units (rad, s, Hz); initial: the start gait of the run '
        "(hand-tuned, with the configuration's base values); final: the best individual.</p>"
    )


def _configs_section(experiment: rdata.Experiment) -> str:
    parts = ["<h2>Configurations</h2>"]
    parts.append(f'<p class="note">From <code>{_e(experiment.source)}</code>.</p>')
    source = Path(experiment.source)
    if source.is_file():
        text = source.read_text(encoding="utf-8", errors="replace")
        parts.append(f"<details><summary>the file</summary><pre>{_e(text)}</pre></details>")
    for r in experiment.runs:
        parts.append(
            f"<details><summary>{_e(r.label)}: <code>{_e(r.name)}</code> as stored</summary>"
            f"<pre>{_e(json.dumps(r.identity, indent=2, sort_keys=True))}</pre></details>"
        )
    return "".join(parts)


# --- the page ------------------------------------------------------------------------------


def _video_name(gait: rdata.StoredGait, video: VideoSettings, replayed_fitness: float) -> str:
    key = json.dumps(
        {
            "params": gait.params,
            "trial": gait.trial,
            "seed": gait.seed,
            "video": repr(video),
            "replayed": replayed_fitness,
        },
        sort_keys=True,
    )
    return f"best-{hashlib.sha256(key.encode()).hexdigest()[:12]}.mp4"


def _best_section(
    experiment: rdata.Experiment,
    store: Store,
    folder: Path,
    page_dir: Path,
    settings: ReportSettings,
    images: list[Path],
    progress: Progress,
) -> tuple[str, Path | None]:
    from gaitopt.params import GaitParams
    from gaitopt.report import figures, phase
    from gaitopt.sim.trial import run_trial

    best = experiment.best_run()
    if best is None:
        return (
            "<h2>Best gait</h2><p>No re-evaluated individual of the simulated robot yet.</p>",
            None,
        )
    gait = rdata.stored_gait(store, best.name)
    params = GaitParams(**gait.params)
    trial_settings = gait.trial_settings()
    progress(f"{experiment.name}: replaying the best gait's stored trial")
    replayed = run_trial(params, trial_settings, gait.seed).fitness
    if replayed == gait.stored_fitness:
        replay = f"replayed now it gives the same fitness, {_num(replayed)}, to the bit"
    else:
        replay = (
            f'<span class="sig">replayed now it gives {_num(replayed, 4)} instead of '
            f"{_num(gait.stored_fitness, 4)}: the simulation or gait code has changed since "
            "this run was stored</span>; the video and Fig. 1 below are today's code"
        )
    parts = [
        "<h2>Best gait</h2>",
        f"<p>Of <b>{_e(best.label)}</b> (<code>{_e(best.name)}</code>): individual "
        f"{gait.individual} from episode {gait.episode}, mean fitness "
        f"<b>{_num(gait.mean_fitness)}</b> over {gait.samples} re-evaluations. Shown: its "
        f"re-evaluation with seed {gait.seed} (stored fitness {_num(gait.stored_fitness)}, "
        f"the one nearest the mean); {replay}.</p>",
    ]
    video_path = None
    if settings.video is not None:
        title = f"{experiment.name}: best gait ({best.label}), seed {gait.seed}"
        video_html, video_path, strip = _video_html(
            gait,
            params,
            trial_settings,
            replayed,
            title,
            folder,
            page_dir,
            video=settings.video,
            embed=settings.embed,
            progress=progress,
        )
        parts.append(video_html)
        images.append(strip)
    parts.append(_parameter_section(gait, best.identity))
    progress(f"{experiment.name}: Fig. 1 from the best gait")
    traces = phase.phase_reset_traces(
        params, trial_settings, gait.seed, duration_s=settings.phase_seconds
    )
    fig1 = figures.phase_reset_plot(traces, folder / "fig1-phase-reset.png")
    images.append(fig1)
    n_resets = len(traces.with_reset.resets)
    deltas = np.array([abs(r[2]) for r in traces.with_reset.resets])
    parts.append(
        "<h3>Phase resetting (Fig. 1)</h3>"
        + _img(fig1, "trunk phase with and without phase resetting", settings.embed, page_dir)
        + f'<p class="note">The best gait, seed {gait.seed}, simulated twice for '
        f"{settings.phase_seconds:g} s: with the phase reset ({n_resets} resets, median |Δ| "
        f"{_num(float(np.median(deltas)) / math.pi if n_resets else None)}π) and without it "
        f"(the same gait; {len(traces.without_reset.contacts)} contacts detected, none "
        "reset).</p>"
    )
    return "".join(parts), video_path


def _video_html(
    gait: rdata.StoredGait,
    params: Any,
    trial_settings: Any,
    replayed_fitness: float,
    title: str,
    folder: Path,
    page_dir: Path,
    *,
    video: VideoSettings,
    embed: bool,
    progress: Progress,
) -> tuple[str, Path, Path]:
    """The video of the best gait, its filmstrip and caption; filmed only when new.

    The file name hashes the gait, seed, video settings and today's replayed fitness,
    so a changed simulation films again instead of showing an old video.
    """
    import dataclasses

    from gaitopt.report import video as rvideo

    vs = video
    if not vs.title:
        vs = dataclasses.replace(vs, title=title)
    video_path = folder / _video_name(gait, vs, replayed_fitness)
    strip = video_path.with_suffix(".png")
    poster = video_path.with_name(video_path.stem + "-poster.png")
    if not (video_path.is_file() and strip.is_file() and poster.is_file()):
        progress("filming the best gait")
        made = rvideo.render_trial(params, trial_settings, gait.seed, video_path, video=vs)
        rvideo.save_stills(made.stills, strip)
        middle = len(made.stills) // 2
        rvideo.save_stills(made.stills[middle : middle + 1], poster)  # shown before it plays
        _write_outcome(video_path.with_suffix(".json"), made.outcome)
    outcome = _read_outcome(video_path.with_suffix(".json"))
    length = (
        "the whole trial"
        if vs.max_seconds is None
        else f"its first {vs.max_seconds:g} s of simulated time"
    )
    if embed:
        src, poster_src = _data_uri(video_path, "video/mp4"), _data_uri(poster, "image/png")
    else:
        src = video_path.relative_to(page_dir).as_posix()
        poster_src = poster.relative_to(page_dir).as_posix()
    caption = (
        f'<p><video controls muted loop preload="metadata" width="{vs.width_px}" '
        f'poster="{poster_src}" src="{src}"></video></p>'
        f'<p class="note">{vs.width_px}×{vs.height_px} at {vs.fps:g} fps, {length}, real '
        "time; the camera follows the trunk; white lines every "
        f"{vs.marks_every_m:g} m from the start, red at d_exp. "
        f"Filmed: {_e(outcome.get('reason', '?'))} after {_num(outcome.get('time_s'), 1)} s, "
        f"{_num(outcome.get('distance_m'), 2)} m. "
        f"File: <code>{_e(video_path.name)}</code>.</p>"
    )
    return caption + _img(strip, "frames of the video", embed, page_dir), video_path, strip


def _write_outcome(path: Path, outcome: Any) -> None:
    path.write_text(json.dumps(outcome.as_dict(), sort_keys=True), encoding="utf-8")


def _read_outcome(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def write_page(
    experiment: rdata.Experiment,
    store: Store,
    out_dir: Path,
    *,
    settings: ReportSettings = ReportSettings(),
    progress: Progress = lambda _message: None,
) -> Page:
    """Draw everything of one experiment and write ``OUT/<name>.html``."""
    from gaitopt.report import figures

    slug = _slug(experiment.name)
    folder = out_dir / slug
    folder.mkdir(parents=True, exist_ok=True)
    images: list[Path] = []
    progress(f"{experiment.name}: box plots")
    box = figures.box_plot(experiment, folder / "boxplot.png")
    images.append(box)
    box_html = _img(box, "box plots of the re-evaluated fitness", settings.embed, out_dir)
    body = [
        f"<h1>{_e(experiment.name)}</h1>",
        f"<p>{_e(experiment.description)}</p>" if experiment.description else "",
        f'<p class="note">Database <code>{_e(store.path)}</code>; written '
        f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())} by "
        "<code>gaitopt report</code>. Run it again after more trials to update this page.</p>",
        _runs_section(experiment),
        _box_section(experiment, box_html),
    ]
    best_html, video = _best_section(experiment, store, folder, out_dir, settings, images, progress)
    body.append(best_html)
    body.append("<h2>Fitness during the search (Fig. 5)</h2>")
    body.append(
        '<p class="note">Every search trial of every episode: dots for trials that reached '
        "d_exp, crosses for falls, open squares for trials that ended short of d_exp without "
        "a fall (the time limit; a robot stopped); the line is "
        "the running best (best mean of any vector tried so far); the diamond is the episode's "
        "best individual re-evaluated (mean, bar from min to max).</p>"
    )
    for r in experiment.runs:
        if not r.search:
            continue
        progress(f"{experiment.name}: Fig. 5 of {r.name}")
        evo = figures.evolution_plot(r, folder / f"fig5-{_slug(r.name)}.png")
        images.append(evo)
        body.append(_img(evo, f"fitness during the search of {r.name}", settings.embed, out_dir))
    body.append(_configs_section(experiment))
    page = out_dir / f"{slug}.html"
    page.write_text(
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>gaitopt report: {_e(experiment.name)}</title><style>{_CSS}</style></head>"
        f"<body>{''.join(body)}</body></html>\n",
        encoding="utf-8",
    )
    return Page(experiment.name, page, tuple(images), video)


def write_report(
    store: Store,
    out_dir: Path | str,
    *,
    settings: ReportSettings = ReportSettings(),
    progress: Progress = lambda _message: None,
) -> list[Page]:
    """One page per experiment in ``store``, and ``index.html`` linking them."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pages = [
        write_page(e, store, out, settings=settings, progress=progress)
        for e in rdata.load_experiments(store)
    ]
    links = "".join(f'<li><a href="{_e(p.path.name)}">{_e(p.experiment)}</a></li>' for p in pages)
    (out / "index.html").write_text(
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>gaitopt report</title><style>{_CSS}</style></head><body>"
        f'<h1>gaitopt report</h1><p class="note">{_e(store.path)}</p>'
        f"<ul>{links or '<li>no experiments stored yet</li>'}</ul></body></html>\n",
        encoding="utf-8",
    )
    return pages
