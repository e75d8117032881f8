"""``gaitopt bench``: what a simulated trial costs on this machine (docs/BENCHMARKS.md)."""

from __future__ import annotations

import argparse
import math

from gaitopt import limits
from gaitopt.cli import options
from gaitopt.cli.argtypes import UsageError, ranged


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``bench`` to the ``gaitopt`` parser."""
    p = subparsers.add_parser(
        "bench",
        help="what a simulated trial costs on this machine (docs/BENCHMARKS.md)",
        description="Physics and trial throughput, parallel efficiency, worker memory, "
        "trial time against d_exp, and a PGRL 2 episode on P1 end to end.",
    )
    options.add_json(p, "the measurements (one object)")
    p.add_argument(
        "--episode-trials",
        type=ranged(limits.EPISODE_TRIALS),
        default=1000,
        metavar="N",
        help="trials of the timed episode (default 1000, the paper's; 0 skips it)",
    )
    options.add_workers(p, every_core=False)
    p.add_argument(
        "--parallel-trials",
        type=ranged(limits.TRIALS),
        default=16,
        help="batch size of the parallel measurement",
    )
    p.add_argument(
        "--max-parallel",
        type=ranged(limits.WORKERS),
        default=None,
        metavar="W",
        help="measure the batch on 1..W workers (default: --workers); W > cores shows "
        "oversubscription",
    )
    p.add_argument(
        "--sim-seconds",
        type=ranged(limits.SIM_SECONDS),
        default=10.0,
        help="simulated time of a throughput run",
    )
    p.add_argument(
        "--repeats",
        type=ranged(limits.REPEATS),
        default=3,
        help="best of this many runs (throughput and the parallel batch)",
    )
    p.add_argument(
        "--episode-serial",
        action="store_true",
        help="also run the episode on one worker: the episode's own parallel efficiency",
    )
    p.add_argument(
        "--quick", action="store_true", help="tiny sizes: checks that it runs, not figures"
    )
    p.set_defaults(func=bench_command)


def bench_command(args: argparse.Namespace) -> int:
    """The options checked, then the measurements (:func:`gaitopt.bench.main_args`)."""
    from gaitopt import bench

    if args.episode_trials < 0:
        raise UsageError(f"--episode-trials must be >= 0, got {args.episode_trials}")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if args.max_parallel is not None and args.max_parallel < 1:
        raise UsageError(f"--max-parallel must be >= 1, got {args.max_parallel}")
    if args.parallel_trials < 1 or args.repeats < 1:
        raise UsageError("--parallel-trials and --repeats must be at least 1")
    if not (math.isfinite(args.sim_seconds) and args.sim_seconds > 0):
        raise UsageError(f"--sim-seconds must be positive, got {args.sim_seconds}")
    return bench.main_args(args)
