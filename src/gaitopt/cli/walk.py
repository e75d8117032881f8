"""``gaitopt walk``: one simulated trial, filmed, shown or replayed from a stored run.

``gaitopt walk`` walks the gait its ``--set`` options describe with the trial its
switches describe; ``--video FILE.mp4`` films the trial offscreen; ``--viewer``
shows it in MuJoCo's window; ``--db PATH --run NAME [--episode E]`` walks the best
gait of a stored run (or of one episode) with the run's own trial settings and the
seed of one of its stored trials, so the replay is that trial. ``--set`` is read
here for ``gaitopt ablation`` too (:func:`parse_assignments`). Bad input: one line
on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gaitopt import limits, numbering
from gaitopt.cli import options
from gaitopt.cli.argtypes import EXIT_USAGE, UsageError, fail, ranged
from gaitopt.cli.options import DEFAULT_DB, video_settings
from gaitopt.outputs import OutputError, check_file
from gaitopt.terminal import TrialProgress

if TYPE_CHECKING:
    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.params import GaitParams, Parameter

EXIT_OK = 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``walk`` to the ``gaitopt`` parser."""
    p = subparsers.add_parser("walk", help="run one simulated walking trial and print its result")
    options.add_seed(p, "seed of the trial's disturbances")
    options.add_gait_values(p)
    options.add_feedback_switches(p)
    options.add_d_exp(p)
    p.add_argument(
        "--time-limit",
        type=ranged(limits.TIME_LIMIT_S),
        default=60.0,
        help="trial time limit (s), at most 600",
    )
    options.add_json(p, "the trial's result")
    options.add_physics(p)
    options.add_robot(p)
    p.add_argument(
        "--video", type=Path, metavar="FILE.mp4", help="film the trial offscreen to an MP4 file"
    )
    p.add_argument(
        "--viewer", action="store_true", help="show the trial in MuJoCo's interactive viewer"
    )
    options.add_video_options(p)
    options.add_db(p, of=" of --run", default=None)
    p.add_argument(
        "--run", default=None, metavar="NAME", help="walk the best gait of this stored run"
    )
    options.add_episode(p, "the best gait")
    defaults = {
        k: p.get_default(k) for k in ("d_exp", "time_limit", "seed", "physics_steps_per_tick")
    }

    def walk(args: argparse.Namespace) -> int:
        return walk_command(args, defaults)

    p.set_defaults(func=walk)


def walk_command(args: argparse.Namespace, defaults: dict[str, Any]) -> int:
    """``gaitopt walk``: the plain trial, or filmed, shown or replayed; ``defaults``:
    the parser's defaults of the options a replay takes from its run."""
    if args.video is not None and args.viewer:
        return fail("--video and --viewer exclude each other")
    if args.run is None and (args.db is not None or args.episode is not None):
        return fail("--db and --episode need --run NAME")
    if args.video is None and not args.viewer and args.run is None:
        return plain_walk(args)
    if args.video is not None:
        try:
            check_file(args.video, option="--video", suffixes=(".mp4",))
        except OutputError as exc:
            return fail(str(exc))
        from gaitopt.report.video import select_headless_gl

        select_headless_gl()  # before anything imports mujoco
    return _walk(args, defaults)


def plain_walk(args: argparse.Namespace) -> int:
    """The trial the options describe, with a progress line; its result on stdout."""
    from gaitopt.sim.trial import run_trial

    params, settings = walk_inputs(args)
    progress = TrialProgress(settings.time_limit_s)
    try:
        outcome = run_trial(params, settings, args.seed, on_tick=progress)
    finally:
        progress.finish()
    if args.json:
        record = outcome.as_dict()
        record["params"] = params.as_dict()
        print(json.dumps(record))
    else:
        print(
            f"{outcome.reason}: {outcome.distance_m:.2f} m in {outcome.time_s:.1f} s, "
            f"average {outcome.speed_mps * 100:.1f} cm/s, "
            f"top {outcome.top_speed_mps * 100:.1f} cm/s, "
            f"fitness {outcome.fitness:.3f} (seed {outcome.seed}, {outcome.wall_s:.2f} s wall)"
        )
        if outcome.message:
            print(outcome.message)
    return EXIT_OK if outcome.reason != "invalid" else EXIT_USAGE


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
                params, settings, seed, args.video, video=video_settings(args, title)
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
        after = video_settings(args, "").after_end_s
        print(
            f"video: {args.video} ({frames} frames, {w}x{h} at {args.fps:g} fps, the last "
            f"{after:g} s after the trial's end{cut})"
        )
    return 0


def walk_title(params: Any, settings: Any, seed: int) -> str:
    """The film's title for ``gaitopt walk``: the gait as changed by ``--set`` and the
    switches that differ from a default trial, and the seed."""
    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.params import scaled_defaults

    default = TrialDefinition()
    robot = settings.robot.description()
    scale = robot.gait_scale()
    start = scaled_defaults(scale)  # Jupp's hand-tuned gait, or that gait scaled to the robot
    steps = settings.physics_steps_per_tick
    changed = [
        f"{name}={value:g}"
        for name, value in params.as_dict().items()
        if value != getattr(start, name)
    ]
    hand_tuned = (
        "hand-tuned gait" if scale.is_reference else f"hand-tuned gait scaled to {robot.name}"
    )
    gait = hand_tuned + (" with " + ", ".join(changed) if changed else "")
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


def parse_assignments(
    items: Sequence[str], parameters: Sequence[Parameter] | None = None
) -> dict[str, float]:
    """``--set`` values by parameter name (:func:`gaitopt.params.parse_assignments`,
    checked against ``parameters``' ranges, default Table I's); a bad one is a
    :class:`UsageError`."""
    from gaitopt.params import parse_assignments as parsed

    try:
        return parsed(items, parameters)
    except ValueError as err:
        raise UsageError(str(err)) from None


def walk_inputs(args: argparse.Namespace) -> tuple[GaitParams, TrialDefinition]:
    """The gait and trial definition that ``gaitopt walk``'s options describe."""
    from gaitopt.cli.own_robot import robot_of
    from gaitopt.definition import world
    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.params import scaled_defaults, with_overrides

    robot = robot_of(args)  # Jupp without --robot
    table = robot.description().parameters()
    start = scaled_defaults(robot.description().gait_scale())
    params = with_overrides(start, parse_assignments(args.set, table), table)
    for option, value, allowed in (
        ("--d-exp", args.d_exp, limits.D_EXP_M),
        ("--time-limit", args.time_limit, limits.TIME_LIMIT_S),
    ):
        why = allowed.problem(value)
        if why is not None:
            raise UsageError(f"{option} {why}")
    settings = TrialDefinition(
        robot=robot,
        d_exp_m=args.d_exp,
        time_limit_s=args.time_limit,
        gyro_feedback=not args.no_gyro,
        phase_reset=not args.no_phase_reset,
        step_feedback=args.step_feedback,
        world=world.NONE if args.no_disturbances else world.NOMINAL,
        physics_steps_per_tick=args.physics_steps_per_tick,
    )
    return params, settings
