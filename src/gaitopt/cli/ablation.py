"""``gaitopt ablation``: fall rate and speed with and without each feedback, over many seeds."""

from __future__ import annotations

import argparse
import json

from gaitopt.cli import options
from gaitopt.cli.argtypes import UsageError
from gaitopt.cli.walk import parse_assignments
from gaitopt.terminal import count_printer


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``ablation`` to the ``gaitopt`` parser."""
    p = subparsers.add_parser(
        "ablation", help="fall rate and speed with and without each feedback, over many seeds"
    )
    options.add_seed_range(p, count=50, per="variant", same="variant")
    options.add_gait_values(p, of="the ablated gait")
    options.add_workers(p)
    options.add_json(p, "the table")
    p.add_argument(
        "--step",
        action="store_true",
        help="ablate the step adjustment too (give its gains: --set k_step_p=... "
        "--set k_step_r=...)",
    )
    options.add_physics(p)
    options.add_robot(p)
    p.set_defaults(func=ablation_command)


def ablation_command(args: argparse.Namespace) -> int:
    """Every variant on the seeds, in worker processes; the table (or JSON) on stdout."""
    from concurrent.futures import ProcessPoolExecutor

    from gaitopt.cli.own_robot import robot_of
    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.params import scaled_defaults, with_overrides
    from gaitopt.sim.ablation import STEP_VARIANTS, VARIANTS, format_table, run_ablation

    if args.seeds < 1 or args.workers < 1:
        raise UsageError("--seeds and --workers must be at least 1")
    choice = robot_of(args)  # Jupp without --robot; its hand-tuned gait scaled to it
    table = choice.description().parameters()
    start = scaled_defaults(choice.description().gait_scale())
    params = with_overrides(start, parse_assignments(args.set, table), table)
    definition = TrialDefinition(robot=choice, physics_steps_per_tick=args.physics_steps_per_tick)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        summaries, _ = run_ablation(
            params,
            seeds,
            settings=definition,
            executor=pool,
            progress=None if args.json else count_printer("ablation"),
            variants=STEP_VARIANTS if args.step else VARIANTS,
        )
    if args.json:
        print(json.dumps([s.__dict__ for s in summaries]))
    else:
        robot = choice.description()
        timestep_ms = 1000 * robot.physics_timestep_s(args.physics_steps_per_tick)
        on = "" if choice == TrialDefinition().robot else f"robot {robot.name}, "
        print(
            f"{on}seeds {seeds.start}..{seeds.stop - 1}, d_exp 4.5 m, disturbances on, "
            f"physics timestep {timestep_ms:.3f} ms"
        )
        print(format_table(summaries))
    return 0
