"""The option groups several subcommands share, each written once: its names, its
checked type, its default and its help.

Each builder adds one group of options to a subcommand's parser; where the
subcommands differ in a default or in what the option refers to, the builder takes
that as an argument and keeps the rest of the help text. :func:`video_settings`
reads the video options back.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

from gaitopt import limits
from gaitopt.cli.argtypes import physics_steps_per_tick, ranged, size
from gaitopt.cli.argtypes import seed as seed_type

if TYPE_CHECKING:
    from gaitopt.report.video import VideoSettings

DEFAULT_DB = Path("runs") / "gaitopt.sqlite"
"""The database every command reads and writes unless ``--db`` names another."""


def add_db(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    *,
    of: str = "",
    default: Path | None = DEFAULT_DB,
) -> None:
    """``--db PATH``: the SQLite database; ``of`` says which runs it holds where that
    matters (``" of --run"``); with ``default=None`` it is only read with another
    option, and the help says so through ``of``."""
    parser.add_argument(
        "--db",
        type=Path,
        default=default,
        help=f"SQLite database{of} (default: {DEFAULT_DB})",
    )


def add_json(parser: argparse.ArgumentParser, what: str = "the result") -> None:
    """``--json``: print ``what`` as JSON on stdout instead of the text."""
    parser.add_argument("--json", action="store_true", help=f"print {what} as JSON on stdout")


def add_quiet(parser: argparse.ArgumentParser) -> None:
    """``--quiet``: no progress lines on stderr."""
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def add_workers(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    *,
    every_core: bool = True,
    note: str = "",
) -> None:
    """``--workers W``: local worker processes, by default every core (the number
    itself, or ``None`` where the command counts the cores: ``every_core=False``);
    ``note`` adds to the help."""
    parser.add_argument(
        "--workers",
        type=ranged(limits.WORKERS),
        default=(os.cpu_count() or 1) if every_core else None,
        help=f"local worker processes (default: every core{note})",
    )


def add_workers_or_scheduler(parser: argparse.ArgumentParser) -> None:
    """``--workers W`` or ``--scheduler ADDRESS``, not both: where an engine's trials run."""
    where = parser.add_mutually_exclusive_group()
    add_workers(where, every_core=False, note="; 1 = in this process")
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run the trials on a Dask distributed scheduler, e.g. tcp://host:8786",
    )


def add_seed(parser: argparse.ArgumentParser, what: str, default: int | None = 0) -> None:
    """``--seed S``: an integer in [0, 2^63 - 1]; ``what`` says what it seeds."""
    parser.add_argument("--seed", type=seed_type, default=default, help=what)


def add_seed_range(parser: argparse.ArgumentParser, *, count: int, per: str, same: str) -> None:
    """``--seeds N --first-seed S``: the seeds S .. S+N-1, one walk each per ``per``
    (``"variant"``), the same seeds for every ``same`` (a paired comparison)."""
    parser.add_argument(
        "--seeds",
        type=ranged(limits.SEEDS),
        default=count,
        help=f"walks per {per}, one per seed (default {count})",
    )
    parser.add_argument(
        "--first-seed",
        type=seed_type,
        default=0,
        help=f"seeds FIRST .. FIRST+SEEDS-1, the same for every {same} (default 0)",
    )


def add_gait_values(parser: argparse.ArgumentParser, of: str = "") -> None:
    """``--set NAME=VALUE`` (repeatable): a Table I parameter of the gait ``of`` names,
    in physical units, the rest the hand-tuned gait's (read by
    :func:`gaitopt.cli.walk.parse_assignments`)."""
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"a Table I parameter of {of or 'the gait'} in physical units, the others "
        "hand-tuned (repeatable); see `gaitopt params`",
    )


def add_d_exp(
    parser: argparse.ArgumentParser, default: float | None = 4.5, *, note: str = ""
) -> None:
    """``--d-exp M``: the distance a trial walks, d_exp (m)."""
    shown = f"{default:g} m" if default is not None else note
    parser.add_argument(
        "--d-exp",
        type=ranged(limits.D_EXP_M),
        default=default,
        help=f"d_exp, the distance to walk in m (default {shown})",
    )


def add_step_feedback(parser: argparse.ArgumentParser) -> None:
    """``--step-feedback``: the step adjustment on."""
    parser.add_argument(
        "--step-feedback",
        action="store_true",
        help="switch the step adjustment on (beyond Sec. V; gains k_step_p, k_step_r: a "
        "no-op for a gait without them)",
    )


def add_feedback_switches(parser: argparse.ArgumentParser) -> None:
    """The trial's switches: ``--no-gyro``, ``--no-phase-reset``, ``--step-feedback``,
    ``--no-disturbances``."""
    parser.add_argument("--no-gyro", action="store_true", help="switch the gyro feedback off")
    parser.add_argument("--no-phase-reset", action="store_true", help="switch the phase reset off")
    add_step_feedback(parser)
    parser.add_argument(
        "--no-disturbances", action="store_true", help="no noise, pushes or spread: deterministic"
    )


def add_physics(parser: argparse.ArgumentParser, *, from_config: bool = False) -> None:
    """``--physics-steps-per-tick N``: the simulation's model, MuJoCo steps per 83 Hz
    control tick. ``from_config``: the default is the configuration's (None here)."""
    from gaitopt import physics
    from gaitopt.robots import describe

    default = physics.PHYSICS_STEPS_PER_TICK
    legacy = physics.LEGACY_PHYSICS_STEPS_PER_TICK
    jupp = describe()
    models = (
        f"{default}: a {1000 * jupp.physics_timestep_s(default):.3f} ms timestep; {legacy}: "
        f"the {1000 * jupp.physics_timestep_s(legacy):.3f} ms model of runs stored before "
        "gaitopt chose it, docs/robot.md"
    )
    shown = (
        f"the configuration's; {models}; another value is another run" if from_config else models
    )
    parser.add_argument(
        "--physics-steps-per-tick",
        type=physics_steps_per_tick,
        default=None if from_config else default,
        metavar="N",
        help=f"the simulation's model: MuJoCo steps per 83 Hz control tick (default {shown})",
    )


def add_robot(parser: argparse.ArgumentParser, *, from_config: bool = False) -> None:
    """``--robot FILE``: a team's robot description (TOML beside its MJCF) instead of
    Jupp, or instead of the configuration's robot (``from_config``)."""
    instead = "the configuration's robot (another robot is another run)" if from_config else "Jupp"
    parser.add_argument(
        "--robot",
        metavar="FILE",
        default=None,
        help=f"a robot description (TOML beside its MJCF; docs/own-robot.md) instead of {instead}",
    )


def add_trials(parser: argparse.ArgumentParser, what: str, default: int | None = None) -> None:
    """``--trials N``: a trial budget; ``what`` says whose and its default."""
    parser.add_argument("--trials", type=ranged(limits.TRIALS), default=default, help=what)


def add_reevals(parser: argparse.ArgumentParser, *, of: str, default: str) -> None:
    """``--reevals R``: re-evaluations with fresh seeds of each gait ``of`` names."""
    parser.add_argument(
        "--reevals",
        type=ranged(limits.REEVALS),
        default=None,
        help=f"R, re-evaluations of {of} with fresh seeds (default: {default})",
    )


def add_run_selection(parser: argparse.ArgumentParser, *, examples: str) -> None:
    """``--run NAME`` and ``--group NAME``, both repeatable: the stored runs a command
    reads; ``examples`` names groups or configurations."""
    parser.add_argument(
        "--run",
        action="append",
        default=None,
        metavar="NAME",
        help="only this run (as gaitopt status names it); repeatable",
    )
    parser.add_argument(
        "--group",
        action="append",
        default=None,
        metavar="NAME",
        help=f"only the runs of this group or configuration ({examples}, a TOML file), "
        "whatever their overrides; repeatable",
    )


def add_episode(parser: argparse.ArgumentParser, what: str) -> None:
    """``--episode N`` (from 1, as gaitopt prints them): with ``--run``, the gait ``what``
    names of that episode only."""
    parser.add_argument(
        "--episode",
        type=ranged(limits.EPISODES),
        default=None,
        metavar="N",
        help=f"with --run: {what} of episode N only (from 1, as gaitopt prints them)",
    )


def add_video_options(
    parser: argparse.ArgumentParser,
    *,
    frame: tuple[int, int] = (640, 360),
    fps: float = 30.0,
) -> None:
    """``--size WxH``, ``--fps F``, ``--video-seconds S``: how a video is filmed (read
    back by :func:`video_settings`)."""
    parser.add_argument(
        "--size",
        type=size,
        default=frame,
        metavar="WxH",
        help=f"frame size ({frame[0]}x{frame[1]})",
    )
    parser.add_argument(
        "--fps", type=ranged(limits.FPS), default=fps, help=f"frames per second ({fps:g})"
    )
    parser.add_argument(
        "--video-seconds",
        type=ranged(limits.VIDEO_SECONDS),
        default=None,
        metavar="S",
        help="film (and simulate) at most S seconds; 0 = the whole trial (default: "
        "the whole trial)",
    )


def video_settings(args: argparse.Namespace, title: str) -> VideoSettings:
    """The video that :func:`add_video_options`'s options describe, checked; raises
    ValueError (or the video's own error) on a bad value."""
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
