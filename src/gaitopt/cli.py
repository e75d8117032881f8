"""The ``gaitopt`` command: argument parsing only, the work is in the library.

Every subcommand returns an exit code: 0 on success, 2 for bad input (with a
one-line message on stderr, never a traceback).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sqlite3
import sys
from collections.abc import Callable, Sequence

from gaitopt import limits, own_robot_cli
from gaitopt.argtypes import (
    EXIT_USAGE,
    OneLineParser,
    UsageError,
    physics_steps_per_tick,
    ranged,
)
from gaitopt.argtypes import seed as seed_type
from gaitopt.experiments import cli as experiments_cli
from gaitopt.lab import cli as lab_cli
from gaitopt.optim import cli as optim_cli
from gaitopt.report import cli as report_cli
from gaitopt.stress import cli as stress_cli
from gaitopt.terminal import TrialProgress
from gaitopt.walk_options import parse_assignments, walk_inputs

EXIT_OK = 0


def _cmd_walk(args: argparse.Namespace) -> int:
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


def _progress_printer(label: str) -> Callable[[int, int], None]:
    """A callback printing ``label: done/total`` on stderr (:func:`terminal.count_printer`)."""
    from gaitopt.terminal import count_printer

    return count_printer(label)


def _cmd_ablation(args: argparse.Namespace) -> int:
    from concurrent.futures import ProcessPoolExecutor

    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.params import DEFAULTS, with_overrides
    from gaitopt.sim.ablation import STEP_VARIANTS, VARIANTS, format_table, run_ablation

    if args.seeds < 1 or args.workers < 1:
        raise UsageError("--seeds and --workers must be at least 1")
    params = with_overrides(DEFAULTS, parse_assignments(args.set))
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        summaries, _ = run_ablation(
            params,
            seeds,
            settings=TrialDefinition(physics_steps_per_tick=args.physics_steps_per_tick),
            executor=pool,
            progress=None if args.json else _progress_printer("ablation"),
            variants=STEP_VARIANTS if args.step else VARIANTS,
        )
    if args.json:
        print(json.dumps([s.__dict__ for s in summaries]))
    else:
        robot = TrialDefinition().robot.description()
        timestep_ms = 1000 * robot.physics_timestep_s(args.physics_steps_per_tick)
        print(
            f"seeds {seeds.start}..{seeds.stop - 1}, d_exp 4.5 m, disturbances on, "
            f"physics timestep {timestep_ms:.3f} ms"
        )
        print(format_table(summaries))
    return EXIT_OK


def _cmd_bench(args: argparse.Namespace) -> int:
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


def _cmd_params(args: argparse.Namespace) -> int:
    from gaitopt.own_robot_cli import parameters_of
    from gaitopt.params import PARAMETER_SETS

    parameters, scaled = parameters_of(args)  # Table I's, or scaled to --robot's robot
    rows = []
    for p in parameters:
        sets = [s.name for s in PARAMETER_SETS.values() if p.name in s.names]
        rows.append(
            {
                "name": p.name,
                "symbol": p.symbol,
                "unit": p.unit,
                "low": p.low,
                "high": p.high,
                "default": p.default,
                "sets": sets,
                "table_i": not p.extension,
                "description": p.description,
            }
        )
    if args.json:
        print(json.dumps(rows, indent=2))
        return EXIT_OK
    print(params_text(rows) + (f"\n{scaled}" if scaled else ""))
    return EXIT_OK


def params_text(rows: Sequence[dict]) -> str:
    """``gaitopt params``'s table: name, the paper's symbol, unit, range, default, sets
    and what the parameter does."""
    sets_width = max(len(",".join(r["sets"])) for r in rows)
    symbol_width = max(len(r["symbol"]) for r in rows)
    lines = [
        f"{'name':17s} {'symbol':{symbol_width}s} {'unit':4s} {'range':>13s} {'default':>7s}  "
        f"{'sets':{sets_width}s}  description"
    ]
    for r in rows:
        rng = f"[{r['low']:.3g}, {r['high']:.3g}]"
        sets = ",".join(r["sets"])
        lines.append(
            f"{r['name']:17s} {r['symbol']:{symbol_width}s} {r['unit']:4s} {rng:>13s} "
            f"{r['default']:>7.3g}  {sets:{sets_width}s}  {r['description']}"
        )
    return "\n".join(lines)


def _add_physics_option(parser: argparse.ArgumentParser) -> None:
    from gaitopt import physics
    from gaitopt.robots import describe

    default = physics.PHYSICS_STEPS_PER_TICK
    jupp = describe()
    parser.add_argument(
        "--physics-steps-per-tick",
        type=physics_steps_per_tick,
        default=default,
        metavar="N",
        help=f"MuJoCo steps per 83 Hz control tick (default {default}: a "
        f"{1000 * jupp.physics_timestep_s(default):.3f} ms timestep; 6 gives the "
        f"{1000 * jupp.physics_timestep_s(physics.LEGACY_PHYSICS_STEPS_PER_TICK):.3f} ms "
        "model of runs stored before gaitopt chose it, docs/robot.md)",
    )


class _VersionAction(argparse.Action):
    """``--version``: one unwrapped line (argparse's own action wraps it), then exit 0."""

    def __init__(self, option_strings: Sequence[str], dest: str, help: str) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, help=help)

    def __call__(self, parser: argparse.ArgumentParser, *args: object) -> None:
        from gaitopt.versions import version_line

        print(version_line())
        parser.exit(EXIT_OK)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="gaitopt",
        description="Stochastic optimisation of bipedal walking (Faber and Behnke).",
    )
    parser.add_argument(
        "--version",
        action=_VersionAction,
        help="print gaitopt's version and those of the libraries its trials depend on",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    walk = sub.add_parser("walk", help="run one simulated walking trial and print its result")
    walk.add_argument("--seed", type=seed_type, default=0, help="seed of the trial's disturbances")
    walk.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a Table I parameter in physical units (repeatable); see `gaitopt params`",
    )
    walk.add_argument("--no-gyro", action="store_true", help="switch the gyro feedback off")
    walk.add_argument("--no-phase-reset", action="store_true", help="switch the phase reset off")
    walk.add_argument(
        "--step-feedback",
        action="store_true",
        help="switch the step adjustment on (beyond Sec. V; gains k_step_p, k_step_r)",
    )
    walk.add_argument(
        "--no-disturbances", action="store_true", help="no noise, pushes or spread: deterministic"
    )
    walk.add_argument(
        "--d-exp", type=ranged(limits.D_EXP_M), default=4.5, help="distance to walk (m)"
    )
    walk.add_argument(
        "--time-limit",
        type=ranged(limits.TIME_LIMIT_S),
        default=60.0,
        help="trial time limit (s), at most 600",
    )
    walk.add_argument("--json", action="store_true", help="print one JSON object")
    _add_physics_option(walk)
    walk.set_defaults(func=_cmd_walk)
    own_robot_cli.add_robot_option(walk)
    report_cli.extend_walk(walk)  # --video, --viewer, --db/--run

    ablation = sub.add_parser(
        "ablation", help="fall rate and speed with and without each feedback, over many seeds"
    )
    ablation.add_argument(
        "--seeds", type=ranged(limits.SEEDS), default=50, help="how many seeds (trials per variant)"
    )
    ablation.add_argument(
        "--first-seed", type=seed_type, default=0, help="seed of the first trial (default 0)"
    )
    ablation.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a Table I parameter of the ablated gait, physical units (repeatable)",
    )
    ablation.add_argument(
        "--workers",
        type=ranged(limits.WORKERS),
        default=os.cpu_count() or 1,
        help="worker processes (default: every core)",
    )
    ablation.add_argument("--json", action="store_true", help="print the table as JSON")
    ablation.add_argument(
        "--step",
        action="store_true",
        help="ablate the step adjustment too (give its gains: --set k_step_p=... "
        "--set k_step_r=...)",
    )
    _add_physics_option(ablation)
    ablation.set_defaults(func=_cmd_ablation)

    params = sub.add_parser("params", help="list the gait parameters of Table I")
    params.add_argument("--json", action="store_true", help="print the parameters as a JSON list")
    params.set_defaults(func=_cmd_params)
    own_robot_cli.add_robot_option(params)

    bench = sub.add_parser(
        "bench",
        help="what a simulated trial costs on this machine (docs/BENCHMARKS.md)",
        description="Physics and trial throughput, parallel efficiency, worker memory, "
        "trial time against d_exp, and a PGRL 2 episode on P1 end to end.",
    )
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument(
        "--episode-trials",
        type=ranged(limits.EPISODE_TRIALS),
        default=1000,
        metavar="N",
        help="trials of the timed episode (default 1000, the paper's; 0 skips it)",
    )
    bench.add_argument(
        "--workers",
        type=ranged(limits.WORKERS),
        default=None,
        help="worker processes (default: every core)",
    )
    bench.add_argument(
        "--parallel-trials",
        type=ranged(limits.TRIALS),
        default=16,
        help="batch size of the parallel measurement",
    )
    bench.add_argument(
        "--max-parallel",
        type=ranged(limits.WORKERS),
        default=None,
        metavar="W",
        help="measure the batch on 1..W workers (default: --workers); W > cores shows "
        "oversubscription",
    )
    bench.add_argument(
        "--sim-seconds",
        type=ranged(limits.SIM_SECONDS),
        default=10.0,
        help="simulated time of a throughput run",
    )
    bench.add_argument(
        "--repeats",
        type=ranged(limits.REPEATS),
        default=3,
        help="best of this many runs (throughput and the parallel batch)",
    )
    bench.add_argument(
        "--episode-serial",
        action="store_true",
        help="also run the episode on one worker: the episode's own parallel efficiency",
    )
    bench.add_argument(
        "--quick", action="store_true", help="tiny sizes: checks that it runs, not figures"
    )
    bench.set_defaults(func=_cmd_bench)

    # one `optimize`: synthetic problems with --problem (optim), else a configuration
    stress_cli.add_parser(sub)
    optimize = optim_cli.add_parser(sub)
    experiments_cli.extend_optimize(optimize)
    experiments_cli.register(sub)
    lab_cli.register(sub)
    report_cli.register(sub)
    own_robot_cli.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or an argument error (2, its line printed)
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    try:
        code = int(args.func(args))
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit
        return code
    except UsageError as err:
        print(f"gaitopt: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except sqlite3.DatabaseError as err:  # a damaged database SQLite's quick_check passed
        db = getattr(args, "db", None)
        print(f"gaitopt: error: {db}: damaged database ({err}); left untouched", file=sys.stderr)
        return EXIT_USAGE
    except ModuleNotFoundError as err:
        if (err.name or "").split(".")[0] != "mujoco":
            raise
        print(
            "gaitopt: error: this command runs the simulated robot, which needs MuJoCo "
            "(not installed): pip install 'gaitopt[sim]'",
            file=sys.stderr,
        )
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("gaitopt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # `gaitopt status --json | head`: the reader left. Stored results are
        # committed as they come; send the rest of the output nowhere, and exit as a
        # process stopped by SIGPIPE does (no traceback at interpreter exit either).
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE


EXIT_BROKEN_PIPE = 141
"""128 + SIGPIPE: what the shell reports for a process a closed pipe stopped."""


if __name__ == "__main__":
    sys.exit(main())
