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
from gaitopt.report.labels import shown_number
from gaitopt.report.video import VideoSettings

Progress = Callable[[str], None]


@dataclass(frozen=True)
class ReportSettings:
    """What ``gaitopt report`` makes.

    Attributes:
        video: how the best gait is filmed (by default the whole trial, at a size and
            rate that keep the filming to about a second per simulated second on
            software OpenGL); None: no video.
        phase_seconds: simulated seconds of the two Fig. 1 trials.
        embed: embed images and video in the page (data URIs) rather than link them.
    """

    video: VideoSettings | None = VideoSettings(width_px=480, height_px=270, fps=15.0)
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


def _png_size(path: Path) -> tuple[int, int]:
    """(width, height) in pixels of a PNG file, from its header."""
    import struct

    head = path.read_bytes()[:24]
    return struct.unpack(">II", head[16:24]) if head[12:16] == b"IHDR" else (0, 0)


def _img(path: Path, alt: str, embed: bool, page_dir: Path, *, scale: float = 1.0) -> str:
    """An image; ``scale`` < 1 shows it at that fraction of its pixels (the figures are
    saved at twice their layout resolution, so they stay sharp on high-density screens)."""
    src = _data_uri(path, "image/png") if embed else path.relative_to(page_dir).as_posix()
    width = _png_size(path)[0]
    size = f' width="{round(width * scale)}"' if width and scale != 1.0 else ""
    return f'<p><img src="{src}" alt="{_e(alt)}"{size}></p>'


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
    from gaitopt.report.figures import notch_fits

    rows = []
    no_notch = []
    for r in experiment.runs:
        s = summarize(r.reeval_fitness)
        if s is None:
            rows.append([_e(r.label), "0"] + ["–"] * 7)
            continue
        if not notch_fits(r.reeval_fitness):
            no_notch.append(f"{_e(r.label)} (n = {s.n})")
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
    box_note = (
        "One box per configuration over its E·K·R re-evaluations: median, quartiles, "
        "whiskers at 1.5 IQR, every value a dot; colours as the legend says. Notch: "
        "median ± 1.57 IQR / √n (boxes whose notches do not overlap differ at about the "
        "5 % level), drawn only where it lies inside the box. "
    )
    if no_notch:
        box_note += (
            "Drawn without a notch, as it would reach past the quartiles (few values or "
            f"a narrow box) and say nothing the box does not: {', '.join(no_notch)}; "
            "the table gives it all the same."
        )
    else:
        box_note += "Every box here has its notch."
    return (
        "<h2>Re-evaluated fitness (box plots)</h2>"
        + image
        + f'<p class="note">{box_note}</p>'
        + summary
        + "<h3>Pairwise comparison</h3>"
        + _tests_section(experiment)
    )


NO_REEVALS_YET = (
    "No box plots yet: no episode has been re-evaluated (the protocol re-evaluates an "
    "episode's K best individuals R times once its search ends). The search so far is "
    "in Fig. 5 below."
)
"""What the page says in place of the box plots while no run has re-evaluations."""

MIN_EPISODES_FOR_TEST = 2
"""The episode-level U test is shown only between configurations with this many."""


def _tests_section(experiment: rdata.Experiment) -> str:
    """The U tests on re-evaluations, then on episodes where there are enough of them.

    Every note is computed from the values tested: the sizes, the smallest p the
    episode counts allow, which configurations were left out and why.
    """
    samples = {r.label: r.reeval_fitness for r in experiment.runs}
    tests = stats.pairwise(samples)
    if not tests:
        return '<p class="note">Pairwise tests need two configurations with values.</p>'
    episodes = {r.label: rdata.episode_medians(r) for r in experiment.runs if r.reevals}
    enough = {k: v for k, v in episodes.items() if len(v) >= MIN_EPISODES_FOR_TEST}
    few = [f"{_e(k)} ({len(v)})" for k, v in episodes.items() if len(v) < MIN_EPISODES_FOR_TEST]
    shown_episodes = len(enough) >= 2
    independence = (
        "These count every re-evaluation as independent, but the K·R of one episode come "
        "from one search: "
        + (
            "the next table, one value per episode, is the fairer test."
            if shown_episodes
            else "with one episode per configuration they compare two searches, not two methods."
        )
    )
    parts = [
        _tests_table(tests, "n A / B"),
        '<p class="note">Two-sided Mann-Whitney U tests of the re-evaluated fitness, '
        "normal approximation with tie and continuity correction; p (Holm): adjusted over "
        f"the {len(tests)} pair{'s' if len(tests) != 1 else ''} of this figure, bold where "
        "below 0.05. P(A &gt; B): the probability that a re-evaluation of A beats one of B "
        f"(ties half), 0.5 = no difference; r = 2 P(A &gt; B) − 1. {independence}</p>",
        "<h3>Episodes as the unit</h3>",
    ]
    if not shown_episodes:
        parts.append(
            '<p class="note">Not shown: the test with the episode as the unit needs at '
            f"least {MIN_EPISODES_FOR_TEST} episodes with re-evaluations in each of two "
            f"configurations, and here there are: {', '.join(few)}. Run more episodes "
            "(<code>gaitopt experiment ... --episodes N</code>) and report again.</p>"
        )
        return "".join(parts)
    episode_tests = stats.pairwise(enough, exact=True)
    sizes = sorted({len(v) for v in enough.values()})
    floor = min(stats.smallest_exact_p(t.n_a, t.n_b) for t in episode_tests)
    each = (
        f"E = {sizes[0]} episodes in each configuration"
        if len(sizes) == 1
        else f"{sizes[0]} to {sizes[-1]} episodes per configuration"
    )
    reach = f" (smallest for any pair here: {floor:.2g}" + (
        "; no pair can reach p &lt; 0.05)" if floor >= 0.05 else ")"
    )
    left_out = (
        f" Left out, with fewer than {MIN_EPISODES_FOR_TEST} episodes: {', '.join(few)}."
        if few
        else ""
    )
    parts += [
        _tests_table(episode_tests, "episodes A / B"),
        '<p class="note">The same tests on one value per episode, its median '
        "re-evaluated fitness (the hand-tuned reference: groups of K·R repetitions); "
        f"exact p where nothing ties. With {each} the smallest possible two-sided p is "
        f"2 / C(n_A + n_B, n_A) before Holm's adjustment{reach}.{left_out}</p>",
    ]
    return "".join(parts)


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


RECOMMENDED_NOTE = (
    "The box plots re-evaluate the protocol's K best individuals by mean fitness (the "
    "paper's rule); for an optimiser that samples each vector once or a few times these "
    "are its luckiest trials. This table re-evaluates what each optimiser itself "
    "recommends after n trials (<code>gaitopt reevaluate</code>: one vector per episode, "
    "R trials with fresh seeds): the gait it would hand a team. One value per episode, "
    "the mean of its R re-evaluations; its own estimate minus them is the median over "
    "the episodes, positive where it promises more than the gait does again."
)


def _recommended_section(experiment: rdata.Experiment, store: Store) -> str:
    """Each optimiser's own recommendation, re-evaluated (empty before gaitopt reevaluate)."""
    from gaitopt.experiments import reevaluate
    from gaitopt.report import team

    rows = []
    for r in experiment.runs:
        extra = store.extra_reevals(r.name, kind=reevaluate.RECOMMENDED)
        for n in sorted({e.at_trials for e in extra}):
            found = reevaluate.reevaluated(store, r.name, reevaluate.RECOMMENDED, n)
            values = team.episode_values(reevaluate.RECOMMENDED, found)
            q1, median, q3 = np.percentile(values, [25, 50, 75])
            optimism = team.estimate_optimism(found)
            rows.append(
                [
                    _e(r.label),
                    f"<code>{_e(r.name)}</code>",
                    str(n),
                    str(len(values)),
                    f"{median:.3f} [{q1:.3f}, {q3:.3f}]",
                    f"{sum(f.fell for f in found)} of {len(found)}",
                    "–" if optimism is None else f"{optimism:+.3f}",
                ]
            )
    if not rows:
        return ""
    header = [
        "configuration",
        "run",
        "after n trials",
        "episodes",
        "median [quartiles] of the episodes",
        "falls",
        "its own estimate minus the re-evaluations",
    ]
    return (
        "<h3>Each optimiser's own recommendation, re-evaluated</h3>"
        + _table(header, rows, left=2)
        + f'<p class="note">{RECOMMENDED_NOTE}</p>'
    )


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
        f"{shown_number(gait.individual)} from episode {shown_number(gait.episode)}, "
        "mean fitness "
        f"<b>{_num(gait.mean_fitness)}</b> over {gait.samples} re-evaluations. Shown: its "
        f"re-evaluation with seed {gait.seed} (stored fitness {_num(gait.stored_fitness)}, "
        f"the one nearest the mean); {replay}.</p>",
    ]
    video_path = None
    if settings.video is not None:
        title = (
            f"{experiment.name}: best gait of {best.label}, episode "
            f"{shown_number(gait.episode)}, seed {gait.seed}"
        )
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
    parts.append(
        "<h3>Phase resetting (Fig. 1)</h3>"
        + _img(
            fig1,
            "trunk phase with and without phase resetting",
            settings.embed,
            page_dir,
            scale=0.5,
        )
        + f'<p class="note">{_fig1_note(traces, gait.seed, settings.phase_seconds)}</p>'
    )
    return "".join(parts), video_path


def _fig1_note(traces: Any, seed: int, seconds: float) -> str:
    """Fig. 1's caption, from the traces it draws: what was simulated and what is shown."""
    from gaitopt.report.figures import phase_window

    on, off = traces.with_reset, traces.without_reset
    n_resets = len(on.resets)
    deltas = np.array([abs(r[2]) for r in on.resets])
    lo, hi = phase_window(traces)

    def ended(trace: Any) -> str:
        outcome = trace.outcome
        if outcome.reason == "fell":
            return f"fell after {outcome.time_s:.1f} s"
        return f"walked the {outcome.time_s:.1f} s"

    return (
        f"The best gait, seed {seed}, simulated twice for up to {seconds:g} s: with the "
        f"phase reset (it {ended(on)}; {n_resets} resets, median |Δ| "
        f"{_num(float(np.median(deltas)) / math.pi if n_resets else None)}π) and without "
        f"it (it {ended(off)}; {len(off.contacts)} contacts detected, none reset). The top "
        f"two panels show t = {lo:.2f} to {hi:.2f} s of that, from just before the first "
        "contact; the bottom one the largest reset within them, close up."
    )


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
    record = video_path.with_suffix(".json")
    if not (video_path.is_file() and strip.is_file() and poster.is_file() and record.is_file()):
        progress("filming the best gait")
        made = rvideo.render_trial(params, trial_settings, gait.seed, video_path, video=vs)
        rvideo.save_stills(made.stills, strip)
        if made.poster is not None:
            rvideo.save_stills([made.poster], poster)  # shown before it plays
        _write_record(record, made)
    filmed = _read_record(record)
    outcome = filmed.get("outcome", {})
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
    from gaitopt.gait.feedback import ContactSettings

    ending = (
        "the film's length cut the trial"
        if filmed.get("cut")
        else f"{_e(outcome.get('reason', '?'))} after {_num(outcome.get('time_s'), 1)} s, "
        f"{_num(outcome.get('distance_m'), 2)} m, fitness {_num(outcome.get('fitness'))}"
    )
    caption = (
        f'<p><video controls muted preload="metadata" width="{vs.width_px}" '
        f'poster="{poster_src}" src="{src}"></video></p>'
        f'<p class="note">{vs.width_px}×{vs.height_px} at {vs.fps:g} fps, {length} in real '
        f"time and {vs.after_end_s:g} s after its end, whose last frames say the outcome "
        f"(here: {ending}). The camera follows the trunk "
        f"({_e(vs.view.removeprefix('camera: '))}); on the floor, checkered in "
        f"{vs.floor_square_m * 100:g} cm squares: rings "
        f"every {vs.marks_every_m:g} m around the start, the red one at d_exp (the trial "
        "ends at that distance from the start, in any direction), the trunk's path in "
        "orange. A sole turns yellow while its heel FSRs read more than "
        f"{ContactSettings().strike_n:g} N (a heel strike to the gait engine). "
        f"File: <code>{_e(video_path.name)}</code>.</p>"
    )
    cycle = filmed.get("cycle_s")
    stills = filmed.get("stills", [])
    if cycle:
        strip_note = (
            f"One gait cycle, from the left heel strike at {cycle[0]:.2f} s to the next at "
            f"{cycle[1]:.2f} s (the cycle nearest the middle of the trial), in "
            f"{len(stills)} side views at equal steps; each says what the heel FSRs read."
        )
    else:
        strip_note = (
            f"{len(stills)} side views spread over the trial (it has no full gait cycle: "
            "fewer than two left heel strikes)."
        )
    strip_html = _img(strip, "the gait's phases: frames of one cycle", embed, page_dir)
    return (
        caption + strip_html + f'<p class="note">{strip_note}</p>',
        video_path,
        strip,
    )


def _write_record(path: Path, made: Any) -> None:
    """What the film showed, beside it: reused while the film is."""
    record = {
        "outcome": made.outcome.as_dict(),
        "cut": made.cut,
        "cycle_s": list(made.cycle_s) if made.cycle_s else None,
        "stills": [[st.time_s, st.contact] for st in made.stills],
    }
    path.write_text(json.dumps(record, sort_keys=True), encoding="utf-8")


def _read_record(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _fig5_note(runs: list[rdata.RunData], limits: tuple[float, float]) -> str:
    """Fig. 5's caption, from the runs drawn: what is clipped, where the line falls."""
    from gaitopt.report import figures

    lo, hi = limits
    values = [p.fitness for r in runs for pts in r.search.values() for p in pts] + [
        v for r in runs for v in r.reeval_fitness
    ]
    clipped = sum(1 for v in values if not lo <= v <= hi)
    falling = [_e(r.label) for r in runs if figures.running_best_falls(r)]
    note = (
        "Every search trial of every episode, trials numbered from 1: dots for trials that "
        "reached d_exp, crosses for falls, open squares for trials that ended short of "
        "d_exp without a fall (the time limit; a robot stopped); the line is the running "
        "best, the best mean fitness of any vector tried so far; the diamond is the "
        "episode's best individual re-evaluated (mean, bar from min to max). All runs share "
        f"one y axis, {lo:.2f} to {hi:.2f}"
    )
    note += (
        f"; {clipped} value{'s' if clipped != 1 else ''} outside it (beyond 3 IQR of all "
        "values) drawn at its edge as open triangles. "
        if clipped
        else ", which holds every value. "
    )
    note += (
        "The running best can fall: a vector that is tried again (sequential sampling; "
        "random search's repeats) counts with the mean of all its trials, so when the "
        "leader scores lower on a repeat its mean drops, and the line with it, to the new "
        "best mean. "
    )
    note += (
        f"It falls in: {', '.join(falling)}."
        if falling
        else "In these runs it never does (no leader was tried again for less)."
    )
    return note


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
    box_path = folder / "boxplot.png"
    if any(r.reeval_fitness for r in experiment.runs):
        progress(f"{experiment.name}: box plots")
        box = figures.box_plot(experiment, box_path)
        images.append(box)
        box_html = _img(
            box, "box plots of the re-evaluated fitness", settings.embed, out_dir, scale=0.5
        )
    else:  # a running experiment before its first episode ends: nothing to draw yet
        box_path.unlink(missing_ok=True)  # an earlier report's plot would show stale data
        box_html = f'<p class="note">{NO_REEVALS_YET}</p>'
    body = [
        f"<h1>{_e(experiment.name)}</h1>",
        f"<p>{_e(experiment.description)}</p>" if experiment.description else "",
        f'<p class="note">Database <code>{_e(store.path)}</code>; written '
        f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())} by "
        f"<code>gaitopt report</code>; {len(experiment.runs)} runs, {_when(experiment.runs)}. "
        "Run it again after more trials to update this page.</p>",
        _runs_section(experiment),
        _box_section(experiment, box_html),
        _recommended_section(experiment, store),
    ]
    best_html, video = _best_section(experiment, store, folder, out_dir, settings, images, progress)
    body.append(best_html)
    body.append("<h2>Fitness during the search (Fig. 5)</h2>")
    searched = [r for r in experiment.runs if r.search]
    limits = figures.fitness_limits(searched)
    body.append(f'<p class="note">{_fig5_note(searched, limits)}</p>')
    for r in searched:
        progress(f"{experiment.name}: Fig. 5 of {r.name}")
        evo = figures.evolution_plot(r, folder / f"fig5-{_slug(r.name)}.png", limits=limits)
        images.append(evo)
        body.append(
            _img(evo, f"fitness during the search of {r.name}", settings.embed, out_dir, scale=0.5)
        )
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
    experiments = rdata.load_experiments(store)
    pages = [write_page(e, store, out, settings=settings, progress=progress) for e in experiments]
    (out / "index.html").write_text(_index_html(store, experiments, pages), encoding="utf-8")
    return pages


def _when(runs: tuple[rdata.RunData, ...]) -> str:
    """From the first trial to the last of some runs, UTC; "no trials yet" without any."""
    first = min((r.first_utc for r in runs if r.first_utc), default=None)
    last = max((r.last_utc for r in runs if r.last_utc), default=None)
    if first is None or last is None:
        return "no trials yet"
    first, last = first.replace("T", " ").rstrip("Z"), last.replace("T", " ").rstrip("Z")
    return f"trials from {first} to {last} UTC"


def _index_html(store: Store, experiments: list[rdata.Experiment], pages: list[Page]) -> str:
    """The index: every experiment with its title, when it ran, and its runs."""
    parts = [
        "<h1>gaitopt report</h1>",
        f'<p class="note">Database <code>{_e(store.path)}</code>; written '
        f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}.</p>",
    ]
    if not pages:
        parts.append("<p>No experiments stored yet.</p>")
    for e, page in zip(experiments, pages, strict=True):
        done = sum(r.episodes_done for r in e.runs)
        planned = sum(r.episodes_planned for r in e.runs)
        rows = [
            [
                _e(r.label),
                f"<code>{_e(r.name)}</code>",
                f"{r.episodes_done}/{r.episodes_planned}",
                str(r.n_search),
                str(len(r.reevals)),
                _num(r.result.best_mean),
            ]
            for r in e.runs
        ]
        parts.append(
            f'<h2><a href="{_e(page.path.name)}">{_e(e.name)}</a></h2>'
            + (f"<p>{_e(e.description)}</p>" if e.description else "")
            + f'<p class="note">{len(e.runs)} run{"s" if len(e.runs) != 1 else ""}, '
            f"{done}/{planned} episodes done, {_when(e.runs)}; from "
            f"<code>{_e(e.source)}</code>.</p>"
            + _table(
                ["configuration", "run", "episodes", "search trials", "re-evaluations", "best"],
                rows,
                left=2,
            )
        )
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>gaitopt report</title><style>{_CSS}</style></head><body>"
        f"{''.join(parts)}</body></html>\n"
    )
