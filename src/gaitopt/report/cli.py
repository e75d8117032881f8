"""Command-line wiring of the report: ``gaitopt report`` and ``walk``'s video options.

``gaitopt walk --video FILE.mp4`` films the trial offscreen; ``--viewer`` shows it
in MuJoCo's window; ``--db PATH --run NAME [--episode E]`` walks the best gait of
a stored run (or of one episode) with the run's own trial settings and the seed of
one of its stored trials, so the replay is that trial. Argument parsing only; the
work is in the library. Bad input: one line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from gaitopt import limits, numbering
from gaitopt.argtypes import EXIT_USAGE, fail, ranged
from gaitopt.outputs import OutputError, check_file, check_folder
from gaitopt.terminal import TrialProgress, counted, step_printer

DEFAULT_DB = Path("runs") / "gaitopt.sqlite"
DEFAULT_OUT = Path("report")


def _size(text: str) -> tuple[int, int]:
    width, sep, height = text.lower().partition("x")
    try:
        if not sep:
            raise ValueError
        return int(width), int(height)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT, e.g. 640x360, got {text!r}"
        ) from None


def _add_video_options(
    parser: argparse.ArgumentParser,
    *,
    default_seconds: float | None,
    size: tuple[int, int] = (640, 360),
    fps: float = 30.0,
) -> None:
    parser.add_argument(
        "--size",
        type=_size,
        default=size,
        metavar="WxH",
        help=f"frame size ({size[0]}x{size[1]})",
    )
    parser.add_argument(
        "--fps", type=ranged(limits.FPS), default=fps, help=f"frames per second ({fps:g})"
    )
    what = "the whole trial" if default_seconds is None else f"{default_seconds:g}"
    parser.add_argument(
        "--video-seconds",
        type=ranged(limits.VIDEO_SECONDS),
        default=default_seconds,
        metavar="S",
        help=f"film (and simulate) at most S seconds; 0 = the whole trial (default: {what})",
    )


def _video_settings(args: argparse.Namespace, title: str) -> Any:
    from gaitopt.report.video import VideoSettings

    seconds = args.video_seconds
    if seconds is not None and (not math.isfinite(seconds) or seconds < 0):
        raise ValueError(f"--video-seconds must be >= 0, got {seconds}")
    video = VideoSettings(
        width_px=args.size[0],
        height_px=args.size[1],
        fps=args.fps,
        max_seconds=None if not seconds else seconds,
        title=title,
    )
    video.check()
    return video


def extend_walk(parser: argparse.ArgumentParser) -> None:
    """Give ``gaitopt walk`` its video, viewer and stored-gait options."""
    plain: Callable[[argparse.Namespace], int] = parser.get_default("func")
    parser.add_argument(
        "--video", type=Path, metavar="FILE.mp4", help="film the trial offscreen to an MP4 file"
    )
    parser.add_argument(
        "--viewer", action="store_true", help="show the trial in MuJoCo's interactive viewer"
    )
    _add_video_options(parser, default_seconds=None)
    parser.add_argument(
        "--db", type=Path, default=None, help=f"with --run: the database ({DEFAULT_DB})"
    )
    parser.add_argument(
        "--run", default=None, metavar="NAME", help="walk the best gait of this stored run"
    )
    parser.add_argument(
        "--episode",
        type=ranged(limits.EPISODES),
        default=None,
        metavar="N",
        help="with --run: the best of episode N (from 1, as gaitopt prints them)",
    )
    defaults = {
        k: parser.get_default(k) for k in ("d_exp", "time_limit", "seed", "physics_steps_per_tick")
    }

    def walk(args: argparse.Namespace) -> int:
        if args.video is not None and args.viewer:
            return fail("--video and --viewer exclude each other")
        if args.run is None and (args.db is not None or args.episode is not None):
            return fail("--db and --episode need --run NAME")
        if args.video is None and not args.viewer and args.run is None:
            return plain(args)
        if args.video is not None:
            try:
                check_file(args.video, option="--video", suffixes=(".mp4",))
            except OutputError as exc:
                return fail(str(exc))
            from gaitopt.report.video import select_headless_gl

            select_headless_gl()  # before anything imports mujoco
        return _walk(args, defaults)

    parser.set_defaults(func=walk)


def _walk(args: argparse.Namespace, defaults: dict[str, Any]) -> int:
    rc = _walk_and_report(args, defaults)
    viewer = sys.modules.get("gaitopt.report.viewer")  # imported only if it was asked for
    if args.viewer and viewer is not None and viewer.VIEWER_OPENED:
        # MuJoCo's passive viewer can crash while its GLFW window is torn down at
        # interpreter exit (google-deepmind/mujoco#790): the trial is over and
        # reported, so leave without that teardown.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(rc)
    return rc


def _walk_and_report(args: argparse.Namespace, defaults: dict[str, Any]) -> int:
    from gaitopt.report.video import VideoError
    from gaitopt.walk_options import walk_inputs

    if args.run is not None:
        changed = [
            flag
            for flag, on in (
                ("--set", bool(args.set)),
                ("--no-gyro", args.no_gyro),
                ("--no-phase-reset", args.no_phase_reset),
                ("--no-disturbances", args.no_disturbances),
                ("--d-exp", args.d_exp != defaults["d_exp"]),
                ("--time-limit", args.time_limit != defaults["time_limit"]),
                (
                    "--physics-steps-per-tick",
                    args.physics_steps_per_tick != defaults["physics_steps_per_tick"],
                ),
            )
            if on
        ]
        if changed:
            return fail(
                f"{', '.join(changed)}: --run replays the stored gait with its run's own "
                "settings; leave them out (or walk without --run)"
            )
        params, settings, seed, title = _stored(args, defaults)
        if params is None:
            return EXIT_USAGE
    else:
        params, settings = walk_inputs(args)
        seed = args.seed
        title = walk_title(params, settings, seed)
    try:
        if args.viewer:
            from gaitopt.report.viewer import show_trial

            outcome = show_trial(params, settings, seed)
            frames = None
        elif args.video is not None:
            from gaitopt.report.video import render_trial

            made = render_trial(
                params, settings, seed, args.video, video=_video_settings(args, title)
            )
            outcome, frames = made.outcome, made.frames
        else:
            from gaitopt.sim.trial import run_trial

            progress = TrialProgress(settings.time_limit_s)
            try:
                outcome, frames = run_trial(params, settings, seed, on_tick=progress), None
            finally:
                progress.finish()
    except (ValueError, VideoError) as exc:
        return fail(str(exc))
    except KeyboardInterrupt:
        print("gaitopt: viewer closed", file=sys.stderr)
        return 0
    if args.json:
        record = outcome.as_dict()
        record["params"] = params.as_dict()
        if frames is not None:
            record["video"] = {"path": str(args.video), "frames": frames, "fps": args.fps}
        print(json.dumps(record))
        return 0
    print(
        f"{outcome.reason}: {outcome.distance_m:.2f} m in {outcome.time_s:.1f} s, "
        f"average {outcome.speed_mps * 100:.1f} cm/s, fitness {outcome.fitness:.3f} "
        f"(seed {seed})"
    )
    if frames is not None:
        w, h = args.size
        cut = ""
        if args.video_seconds and args.video_seconds < settings.time_limit_s:
            cut = f"; the trial was cut at {args.video_seconds:g} s by --video-seconds"
        after = _video_settings(args, "").after_end_s
        print(
            f"video: {args.video} ({frames} frames, {w}x{h} at {args.fps:g} fps, the last "
            f"{after:g} s after the trial's end{cut})"
        )
    return 0


def walk_title(params: Any, settings: Any, seed: int) -> str:
    """The film's title for ``gaitopt walk``: the gait as changed by ``--set`` and the
    switches that differ from a default trial, and the seed."""
    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.params import DEFAULTS

    default = TrialDefinition()
    robot = settings.robot.description()
    steps = settings.physics_steps_per_tick
    changed = [
        f"{name}={value:g}"
        for name, value in params.as_dict().items()
        if value != getattr(DEFAULTS, name)
    ]
    gait = "hand-tuned gait" + (" with " + ", ".join(changed) if changed else "")
    switches = [
        text
        for text, on in (
            ("no gyro feedback", not settings.gyro_feedback),
            ("no phase reset", not settings.phase_reset),
            ("no disturbances", settings.world != default.world),
            (f"d_exp {settings.d_exp_m:g} m", settings.d_exp_m != default.d_exp_m),
            (
                f"physics timestep {1000 * robot.physics_timestep_s(steps):.3f} ms",
                steps != default.physics_steps_per_tick,
            ),
        )
        if on
    ]
    return ", ".join([f"gaitopt walk: {gait}", *switches, f"seed {seed}"])


def _stored(args: argparse.Namespace, defaults: dict[str, Any]) -> tuple[Any, Any, int, str]:
    from gaitopt.experiments.opening import open_store
    from gaitopt.experiments.store import StoreError
    from gaitopt.params import GaitParams
    from gaitopt.report.data import GaitLookupError, stored_gait

    db = args.db or DEFAULT_DB
    try:
        with open_store(db, read_only=True) as store:
            episode = None if args.episode is None else numbering.stored(args.episode)
            gait = stored_gait(store, args.run, episode)
    except (StoreError, GaitLookupError) as exc:
        fail(str(exc.args[0] if exc.args else exc))
        return None, None, 0, ""
    seed = gait.seed if args.seed == defaults["seed"] else args.seed
    where = f"episode {numbering.shown(gait.episode)}" + (
        f", individual {numbering.shown(gait.individual)}" if gait.individual is not None else ""
    )
    stored = "" if gait.stored_fitness is None else f" (stored fitness {gait.stored_fitness:.3f})"
    print(f"{args.run}: best of {where}, seed {seed}{stored}", file=sys.stderr)
    return (
        GaitParams(**gait.params),
        gait.trial_settings(),
        seed,
        f"{gait.label or args.run}: best gait, {where}",
    )


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``gaitopt report`` to the ``gaitopt`` parser."""
    p = subparsers.add_parser(
        "report",
        help="one self-contained HTML page per stored experiment, with figures and a video",
        description="For every experiment in --db: notched box plots with pairwise "
        "Mann-Whitney U tests, Fig. 5 for every run, the best gait as a video with "
        "Table II and Fig. 1, the configurations and how long it took. Writes "
        "OUT/<experiment>.html (images and video embedded), the PNGs and MP4 in "
        "OUT/<experiment>/, and OUT/index.html. Run it again after more trials to update.",
    )
    p.add_argument("--db", type=Path, default=DEFAULT_DB, help=f"database ({DEFAULT_DB})")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"folder ({DEFAULT_OUT})")
    p.add_argument("--no-video", action="store_true", help="no video of the best gait")
    p.add_argument(
        "--link", action="store_true", help="link images and video instead of embedding them"
    )
    _add_video_options(p, default_seconds=None, size=(480, 270), fps=15.0)
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=report_command)

    p = subparsers.add_parser(
        "findings",
        help="the paper's findings (Sec. VIII) tested on the stored runs, one verdict each",
        description=(
            "Prints docs/reproduction.md's tables as markdown. For every finding of "
            "Sec. VIII whose group (fig2, fig3, params) is in --db: both configurations' "
            "medians, quartiles, notch intervals and best individuals; the exact "
            "Mann-Whitney U test on the episode medians and the test on all "
            "re-evaluations, both Holm-adjusted over the group's comparisons; a verdict "
            "from the episode-level test; and a line counting the verdicts. Then: which "
            "method a team should use (fig2 and peers, from gaitopt reevaluate); every "
            "parameter set of params against P1, and where its search moved each "
            "parameter; a control (one configuration stored in two groups under two "
            "names, tested as a finding is); race-cma's lead tested on the group "
            "confirm, where it is stored; and each run's trials, core-hours, wall time "
            "and best gait's speed. On the whole study this takes a minute or two; on a "
            "terminal, stderr says what it is doing meanwhile."
        ),
    )
    p.add_argument("--db", type=Path, default=DEFAULT_DB, help=f"database ({DEFAULT_DB})")
    p.add_argument(
        "--group",
        action="append",
        metavar="NAME",
        help="only the findings of this group (fig2, fig3, params); repeatable",
    )
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=findings_command)


REPORT_MODULES = ("matplotlib",)
VIDEO_MODULES = ("PIL", "imageio_ffmpeg")
"""What ``gaitopt report`` imports from its extra (the video's only without --no-video)."""


def missing_modules(names: Sequence[str]) -> list[str]:
    """Those of ``names`` that cannot be imported here (looked up, not imported)."""
    import importlib.util

    missing = []
    for name in names:
        try:
            found = importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            missing.append(name)
    return missing


def report_command(args: argparse.Namespace) -> int:
    """``gaitopt report``: write the pages, print where they are."""
    from gaitopt.report.video import select_headless_gl

    if not args.no_video:
        select_headless_gl()  # before anything imports mujoco
    from gaitopt.experiments.opening import open_store
    from gaitopt.experiments.store import StoreError
    from gaitopt.report.html import ReportSettings, write_report
    from gaitopt.report.video import VideoError

    try:
        video = None if args.no_video else _video_settings(args, "")
        check_folder(args.out, option="--out")
    except (ValueError, OutputError) as exc:
        return fail(str(exc))
    missing = missing_modules(REPORT_MODULES + (() if args.no_video else VIDEO_MODULES))
    if missing:  # said before --out is made: a refused report leaves no folder
        return fail(
            f"the report needs its extra: pip install 'gaitopt[report]' (no module "
            f"{', '.join(missing)}); nothing written"
        )
    settings = ReportSettings(video=video, embed=not args.link)

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"report: {message}", file=sys.stderr, flush=True)

    try:
        with open_store(args.db, read_only=True) as store:
            pages = write_report(store, args.out, settings=settings, progress=progress)
    except StoreError as exc:
        return fail(str(exc))
    except VideoError as exc:
        return fail(f"{exc} (or use --no-video)")
    except ImportError as exc:
        return fail(f"the report needs its extra: pip install 'gaitopt[report]' ({exc})")
    if not pages:
        print(f"{args.db}: no experiments stored yet; wrote {args.out / 'index.html'}")
    for page in pages:
        print(page.path)
    return 0


def findings_command(args: argparse.Namespace) -> int:
    """``gaitopt findings``: the verdict table of docs/reproduction.md, as markdown."""
    from gaitopt.experiments.config import ConfigError
    from gaitopt.experiments.engine import ReplayError
    from gaitopt.experiments.opening import open_store
    from gaitopt.experiments.store import StoreError
    from gaitopt.report import calibration, confirm, findings, moves, replicates
    from gaitopt.report import data as rdata
    from gaitopt.report import team as teams

    known = list(dict.fromkeys(f.group for f in findings.PAPER_FINDINGS))
    chosen = args.group or known
    unknown = [g for g in chosen if g not in known]
    if unknown:
        return fail(f"--group {unknown[0]!r}: the paper's findings are in {', '.join(known)}")
    progress = step_printer("findings", quiet=args.quiet)
    try:
        with open_store(args.db, read_only=True) as store:
            progress(f"reading the trials of {counted(len(store.runs()), 'run')}")
            everything = rdata.load_experiments(store)
            progress("reading the re-evaluations (the team's tables)")
            team = _team_entries(store, everything)
            confirming = _team_entries(
                store, everything, (confirm.GROUP,), early=(), kinds=(confirm.KIND,)
            )
            extra = _extra_costs(store, everything)
            moved = {
                run.configuration: moves.run_moves(
                    run.identity, moves.best_of_each_episode(store.individuals(run.name))
                )
                for e in everything
                if e.name == findings.PARAMS_GROUP and (args.group is None or e.name in chosen)
                for run in e.runs
                if moves.measurable(run.identity)
            }
            calibrated = []
            if args.group is None:
                progress("replaying race-cma's episodes (how sure it says it is)")
                calibrated = calibration.calibrations(store)
    except (StoreError, ReplayError, ConfigError) as exc:
        return fail(str(exc))
    progress("testing the findings")
    groups = chosen if args.group else [*known, *teams.TEAM_GROUPS, confirm.GROUP]
    experiments = [e for e in everything if e.name in groups]
    if not experiments:
        print(f"{args.db}: no runs of {', '.join(dict.fromkeys(groups))} stored yet")
        return 0
    wanted = [f for f in findings.PAPER_FINDINGS if f.group in chosen]
    sections = []
    moved = {name: m for name, m in moved.items() if m and m[0].deltas}
    if moved:
        sections.append(
            f"## Sec. VIII-C: where the search moved each parameter\n\n{moves.table(moved)}"
        )
    controls = replicates.replicates(experiments)
    if controls:
        sections.append(f"## {replicates.HEADING}\n\n" + replicates.table(controls))
    runs = {r.name: r for e in experiments if e.name == confirm.GROUP for r in e.runs}
    if runs:
        episodes = {name: (r.episodes_done, r.episodes_planned) for name, r in runs.items()}
        sections.append(
            "## race-cma's lead on episodes of its own (group confirm)\n\n"
            + confirm.table(confirm.answers(confirming, episodes))
            + "\n\n"
            + confirm.NOTE
        )
    if calibrated:
        sections.append(
            f"## {calibration.HEADING}\n\n"
            + calibration.table(calibrated)
            + "\n\n"
            + calibration.NOTE
        )
    team = team if args.group is None else ()
    print(findings.page(experiments, wanted, team, extra, sections))
    return 0


def _extra_costs(store: Any, experiments: list[Any]) -> dict[str, tuple[int, float]]:
    """By run name: its ``gaitopt reevaluate`` trials and their wall seconds added up."""
    out = {}
    for e in experiments:
        for run in e.runs:
            rows = store.extra_reevals(run.name)
            if rows:
                out[run.name] = (len(rows), sum(r.duration_s for r in rows))
    return out


def _team_entries(
    store: Any,
    experiments: list[Any],
    groups: tuple[str, ...] | None = None,
    early: tuple[int, ...] | None = None,
    kinds: tuple[str, ...] | None = None,
) -> list[Any]:
    """Each method of ``groups`` (default: the team's) at the budgets ``early``
    (default: the team's 200 trials) and at its own budget, each way of choosing its
    gait in ``kinds`` (default: both), where ``gaitopt reevaluate`` (or the protocol)
    stored them."""
    from gaitopt.experiments import reevaluate
    from gaitopt.report import team as teams

    groups = teams.TEAM_GROUPS if groups is None else groups
    early = teams.TEAM_AT_TRIALS if early is None else early
    kinds = reevaluate.KINDS if kinds is None else kinds
    entries = []
    for kind in kinds:
        for at_own_budget in (False, True):
            for e in experiments:
                if e.name not in groups:
                    continue
                for run in e.runs:
                    budget = int(run.identity.get("budget_trials", 0))
                    if run.identity["optimizer"]["method"] == "reference" or not budget:
                        continue
                    for n in (budget,) if at_own_budget else early:
                        if n >= budget and not at_own_budget:
                            continue
                        rows = reevaluate.reevaluated(store, run.name, kind, n)
                        if rows:
                            values = teams.episode_values(kind, rows)
                            falls = sum(r.fell for r in rows)
                            entries.append(
                                teams.TeamEntry(
                                    run.name,
                                    kind,
                                    n,
                                    values,
                                    group=e.name,
                                    falls=falls,
                                    reevals=len(rows),
                                    optimism=teams.estimate_optimism(rows),
                                    method=run.identity["optimizer"]["method"],
                                )
                            )
    return entries
