"""The best gait's section of an experiment's page: its stored trial replayed, its
video and filmstrip (filmed only when new), Table II, and Fig. 1 with its caption."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt.experiments.store import Store
from gaitopt.report import data as rdata
from gaitopt.report import html_parts as h
from gaitopt.report.labels import shown_number
from gaitopt.report.video import VideoSettings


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


def best_section(
    experiment: rdata.Experiment,
    store: Store,
    folder: Path,
    page_dir: Path,
    settings: h.ReportSettings,
    images: list[Path],
    progress: h.Progress,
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
    try:
        gait = rdata.stored_gait(store, best.name)
        trial_settings = gait.trial_settings()
    except ValueError as exc:  # its robot's file gone or edited since the run was stored
        progress(f"{experiment.name}: the best gait is not replayed: {exc}")
        return (
            f"<h2>Best gait</h2><p>Of <b>{h.esc(best.label)}</b> (<code>{h.esc(best.name)}"
            f"</code>): not replayed, filmed or tabled, as its robot cannot be built: "
            f"{h.esc(str(exc))}. With the robot's file as the run had it, the next report "
            "shows it.</p>",
            None,
        )
    params = GaitParams(**gait.params)
    progress(f"{experiment.name}: replaying the best gait's stored trial")
    replayed = run_trial(params, trial_settings, gait.seed).fitness
    if replayed == gait.stored_fitness:
        replay = f"replayed now it gives the same fitness, {h.num(replayed)}, to the bit"
    else:
        replay = (
            f'<span class="sig">replayed now it gives {h.num(replayed, 4)} instead of '
            f"{h.num(gait.stored_fitness, 4)}: the simulation or gait code has changed since "
            "this run was stored</span>; the video and Fig. 1 below are today's code"
        )
    parts = [
        "<h2>Best gait</h2>",
        f"<p>Of <b>{h.esc(best.label)}</b> (<code>{h.esc(best.name)}</code>): individual "
        f"{shown_number(gait.individual)} from episode {shown_number(gait.episode)}, "
        "mean fitness "
        f"<b>{h.num(gait.mean_fitness)}</b> over {gait.samples} re-evaluations. Shown: its "
        f"re-evaluation with seed {gait.seed} (stored fitness {h.num(gait.stored_fitness)}, "
        f"the one nearest the mean); {replay}.</p>",
    ]
    video_path = None
    if settings.video is not None:
        title = f"{best.label}: best gait, episode {shown_number(gait.episode)}"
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
        + h.img(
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
        f"{h.num(float(np.median(deltas)) / math.pi if n_resets else None)}π) and without "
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
    progress: h.Progress,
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
        src, poster_src = h.data_uri(video_path, "video/mp4"), h.data_uri(poster, "image/png")
    else:
        src = video_path.relative_to(page_dir).as_posix()
        poster_src = poster.relative_to(page_dir).as_posix()
    from gaitopt.gait.feedback import ContactSettings

    ending = (
        "the film's length cut the trial"
        if filmed.get("cut")
        else f"{h.esc(outcome.get('reason', '?'))} after {h.num(outcome.get('time_s'), 1)} s, "
        f"{h.num(outcome.get('distance_m'), 2)} m, fitness {h.num(outcome.get('fitness'))}"
    )
    caption = (
        f'<p><video controls muted preload="metadata" width="{vs.width_px}" '
        f'poster="{poster_src}" src="{src}"></video></p>'
        f'<p class="note">{vs.width_px}×{vs.height_px} at {vs.fps:g} fps, {length} in real '
        f"time and {vs.after_end_s:g} s after its end, whose last frames say the outcome "
        f"(here: {ending}). The camera follows the trunk "
        f"({h.esc(vs.view.removeprefix('camera: '))}); on the floor, checkered in "
        f"{vs.floor_square_m * 100:g} cm squares: rings "
        f"every {vs.marks_every_m:g} m around the start, the red one at d_exp (the trial "
        "ends at that distance from the start, in any direction), the trunk's path in "
        "orange. A sole turns yellow while its heel FSRs read more than "
        f"{ContactSettings().strike_n:g} N (a heel strike to the gait engine). "
        f"File: <code>{h.esc(video_path.name)}</code>.</p>"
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
    strip_html = h.img(strip, "the gait's phases: frames of one cycle", embed, page_dir)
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


def _parameter_section(gait: rdata.StoredGait, identity: dict[str, Any]) -> str:
    rows = []
    for row in rdata.parameter_table(identity, gait.params):
        unit = "" if row.unit == "1" else row.unit
        fmt = "{:.4g}"
        rows.append(
            [
                h.symbol_html(row.symbol),
                f"<code>{h.esc(row.name)}</code>",
                f"[{fmt.format(row.low)}, {fmt.format(row.high)}] {h.esc(unit)}",
                fmt.format(row.initial),
                f'<span class="sig">{fmt.format(row.final)}</span>'
                if row.searched
                else fmt.format(row.final),
                "searched" if row.searched else "fixed",
            ]
        )
    robot = (identity.get("trial") or {}).get("robot") or {}
    scaled = (
        f"; ranges and hand-tuned gait scaled to robot {h.esc(str(robot.get('name')))} "
        "(docs/own-robot.md)"
        if identity.get("space") is None and rdata.gait_scale(identity) is not None
        else ""
    )
    return (
        "<h3>Table II: parameter values before and after optimisation</h3>"
        + h.table(["parameter", "name", "range", "initial value", "final value", ""], rows, left=2)
        + '<p class="note">Physical units (rad, s, Hz); initial: the start gait of the run '
        "(hand-tuned, with the configuration's base values); final: the best individual"
        f"{scaled}.</p>"
    )
