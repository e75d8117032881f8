"""``gaitopt stress``: walk gaits over a ladder of robots and worlds (argument wiring).

    gaitopt stress                                   # the hand-tuned gait, the default ladder
    gaitopt stress --set psi=1.8 --set a_swing=0.12  # ... against the hand-tuned gait
    gaitopt stress --run race-cma --db study.sqlite  # each episode's recommendation
    gaitopt stress --gaits gaits.json --family family.toml --seeds 20 --json
    gaitopt stress --robot kid.toml                  # a team's robot (docs/own-robot.md)
    gaitopt stress --run race-cma --journal walks.jsonl --out cells.json  # resumable

Every gait walks every condition with the same seeds (a paired comparison). Per
condition: falls with Wilson's 95 % interval and the median average speed.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Callable
from pathlib import Path

from gaitopt import limits
from gaitopt.cli import options
from gaitopt.cli.argtypes import EXIT_INTERRUPTED, fail, ranged


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``stress`` to the ``gaitopt`` parser."""
    p = subparsers.add_parser(
        "stress",
        help="walk gaits over pushes, robot variants and floors: falls and speed per condition",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    options.add_gait_values(p, of="a gait walked besides the hand-tuned one")
    p.add_argument(
        "--gaits",
        type=Path,
        metavar="FILE.json",
        help='named gaits: {"NAME": {"psi": 1.8, ...}, ...}',
    )
    p.add_argument(
        "--run",
        action="append",
        default=[],
        metavar="NAME",
        help="a stored run: its optimiser's recommendation of each finished episode",
    )
    options.add_episode(p, "the recommendation")
    p.add_argument(
        "--at",
        type=ranged(limits.TRIALS),
        metavar="N",
        help="with --run: the recommendation after N trials (default: the budget), of "
        "every episode that has got so far, finished or still running",
    )
    options.add_db(p, of=" of --run")
    p.add_argument(
        "--family",
        type=Path,
        metavar="FILE.toml",
        help="conditions of your own (default: the built-in ladder, docs/robustness.md)",
    )
    options.add_robot(p)
    options.add_seed_range(p, count=20, per="gait and condition", same="gait")
    options.add_d_exp(p)
    options.add_step_feedback(p)
    options.add_workers(p)
    options.add_json(p, "the cells")
    p.add_argument(
        "--out",
        type=Path,
        metavar="FILE.json",
        help="also write the cells as JSON to this file (as --json prints them)",
    )
    p.add_argument(
        "--journal",
        type=Path,
        metavar="FILE.jsonl",
        help="keep every walk in this file as it finishes; the same command again with "
        "the same journal walks only what is missing (a long stress test resumes)",
    )
    p.add_argument(
        "--plot",
        type=Path,
        metavar="FILE.png",
        help="draw falls and speed per condition (the [report] extra)",
    )
    p.add_argument(
        "--no-hand-tuned",
        action="store_true",
        help="leave the hand-tuned gait out (it is the speed reference otherwise)",
    )
    p.set_defaults(func=stress_command)


def stress_command(args: argparse.Namespace) -> int:
    from gaitopt.cli.own_robot import robot_of
    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.outputs import OutputError, check_file
    from gaitopt.stress import conditions as cond
    from gaitopt.stress import gaits as sources
    from gaitopt.stress.journal import Journal, JournalError
    from gaitopt.stress.walks import stress, table

    if (args.episode is not None or args.at is not None) and not args.run:
        return fail("--episode and --at choose among the episodes of --run NAME")
    robot = robot_of(args)  # Jupp without --robot
    try:
        gaits = [] if args.no_hand_tuned else [sources.hand_tuned(robot=robot)]
        if args.set:
            values = sources.parse_assignments(args.set, robot)
            gaits.append(sources.hand_tuned(values, robot))
        if args.gaits is not None:
            gaits += sources.from_json_file(args.gaits, robot)
        for run in args.run:
            gaits += sources.recommended(
                args.db, run, episode=args.episode, at=args.at, robot=robot
            )
        if not gaits:
            return fail("--no-hand-tuned leaves no gait: give --set, --gaits or --run")
        sources.check_count(gaits)
        family = cond.load_family(args.family, robot) if args.family else cond.default_ladder(robot)
        if args.plot is not None:
            check_file(args.plot, option="--plot", suffixes=(".png", ".svg", ".pdf"))
            _check_plotting()
        if args.out is not None:
            check_file(args.out, option="--out", suffixes=(".json",))
    except (sources.GaitSourceError, cond.FamilyError, OutputError, ImportError) as exc:
        return fail(str(exc))
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    if seeds.stop - 1 > limits.SEED.high:
        return fail(f"--first-seed {args.first_seed}: the last seed is above {limits.SEED.high}")
    base = TrialDefinition(d_exp_m=args.d_exp, step_feedback=args.step_feedback)
    total = len(gaits) * len(family) * len(seeds)
    progress = _progress(total, sys.stderr.isatty()) if not args.json else None
    with contextlib.ExitStack() as stack:
        try:
            store = stack.enter_context(Journal(args.journal)) if args.journal else None
        except JournalError as exc:
            return fail(str(exc))
        try:
            executor = None
            if args.workers > 1:
                from concurrent.futures import ProcessPoolExecutor

                executor = stack.enter_context(ProcessPoolExecutor(max_workers=args.workers))
            cells = stress(
                gaits, family, seeds, base=base, executor=executor, progress=progress, store=store
            )
        except KeyboardInterrupt:
            kept = (
                f"the walks done are kept in {args.journal}: run the same command to go on"
                if args.journal
                else "nothing was written"
            )
            print(f"\ngaitopt: interrupted; {kept}", file=sys.stderr)
            return EXIT_INTERRUPTED
    if args.plot is not None:
        from gaitopt.report.stress_plot import draw

        draw(cells, family, args.plot)
    result = {
        "robot": robot.as_dict(),
        "seeds": [seeds.start, seeds.stop - 1],
        "d_exp_m": args.d_exp,
        "step_feedback": args.step_feedback,
        "conditions": [_condition_dict(c) for c in family],
        "cells": [c.as_dict() for c in cells],
    }
    if args.out is not None:
        from gaitopt.outputs import atomic_write

        with atomic_write(args.out) as tmp:
            tmp.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    reference = None if args.no_hand_tuned else sources.HAND_TUNED
    on = f" on robot {robot.name} ({robot.file})" if robot.file else ""
    print(
        f"{len(gaits)} gaits x {len(family)} conditions x {len(seeds)} seeds "
        f"({seeds.start}..{seeds.stop - 1}){on}, {args.d_exp:g} m walks; "
        "falls with Wilson's 95 % interval, median average speed"
        + (" (x: against the hand-tuned gait)" if reference else "")
    )
    print(table(cells, reference))
    if args.plot is not None:
        print(f"plot: {args.plot}")
    return 0


def _condition_dict(condition: object) -> dict[str, object]:
    """A condition as JSON: its name, robot choice and world."""
    return {
        "name": condition.name,  # type: ignore[attr-defined]
        "robot": condition.robot.as_dict(),  # type: ignore[attr-defined]
        "world": condition.world.as_dict(),  # type: ignore[attr-defined]
    }


def _check_plotting() -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ImportError("--plot needs matplotlib: pip install -e '.[report]'") from None


def _progress(total: int, terminal: bool) -> Callable[[int, int], None]:
    """``stress: done/total walks`` on stderr: one line kept up to date on a terminal,
    a line per tenth of the work into a file."""
    step = max(1, total // 10)

    def show(done: int, _total: int) -> None:
        if terminal:
            end = "\n" if done == total else ""
            print(f"\rstress: {done}/{total} walks", end=end, file=sys.stderr, flush=True)
        elif done % step == 0 or done == total:
            print(f"stress: {done}/{total} walks", file=sys.stderr, flush=True)

    return show
