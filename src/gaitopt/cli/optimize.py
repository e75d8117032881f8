"""``gaitopt optimize``: one episode of one optimiser, on the simulated robot (a
configuration, stored and resumable) or on a synthetic ``--problem`` (nothing stored).

    gaitopt optimize [--config NAME|FILE] [--trials N] [--seed S] [--db PATH]
    gaitopt optimize --problem cliff --dim 8 --method pgrl --preset pgrl2 \
        --trials 1000 --seed 0 --json

Bad input gives one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import json

from gaitopt import limits
from gaitopt.cli import options
from gaitopt.cli.argtypes import fail, ranged, setting
from gaitopt.cli.experiment import execute, plans
from gaitopt.cli.guards import guarded
from gaitopt.cli.own_robot import robot_override
from gaitopt.experiments import config as cfg
from gaitopt.experiments.engine import RunPlan
from gaitopt.experiments.objectives import base_gait
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.tables import params_table
from gaitopt.names import unknown as unknown_name
from gaitopt.numbering import shown
from gaitopt.optim import registry
from gaitopt.optim.peers import MissingExtraError
from gaitopt.optim.problems import problem_names

DEFAULT_CONFIG = "pgrl2"
"""``gaitopt optimize`` with no option: PGRL 2 on P1 from the hand-tuned gait."""

OPTIMIZE_DESCRIPTION = f"""One episode of one optimiser.

On the simulated robot: a configuration (default {DEFAULT_CONFIG}: PGRL 2 on P1 from the
hand-tuned gait), stored in --db and resumed by running the same command again;
ends with the best parameters in physical units.

    gaitopt optimize [--config NAME|FILE] [--trials N] [--seed S] [--db PATH]
                     [--workers W | --scheduler ADDRESS] [--json]

On a synthetic problem (nothing stored):

    gaitopt optimize --problem cliff --dim 8 --method pgrl --preset pgrl2 \\
        --trials 1000 --seed 0 --json

Bad input gives one line on stderr and exit code 2.
"""

SYNTHETIC_DEFAULTS = {"trials": 1000, "seed": 0, "method": "pgrl", "dim": 8}
"""``--problem``'s defaults; without it a configuration's own apply (None here)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``optimize`` to the ``gaitopt`` parser."""
    p = subparsers.add_parser(
        "optimize",
        help="one optimisation episode: on the simulated robot, or on a synthetic --problem",
        description=OPTIMIZE_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--problem", help=f"synthetic problem: {', '.join(problem_names())}")
    p.add_argument(
        "--dim",
        type=ranged(limits.DIMENSIONS),
        default=None,
        help="N, dimensions of the problem (default 8)",
    )
    p.add_argument("--method", default=None, help=f"{', '.join(registry.methods())}")
    p.add_argument("--preset", help="a preset of the method (see --list)")
    options.add_trials(p, "trial budget (default 1000)")
    options.add_seed(p, "seeds the optimiser and the noise", default=None)
    p.add_argument(
        "--set",
        dest="settings",
        type=setting,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a setting, e.g. --set eta_min=0.2 --set eta_unit=box",
    )
    options.add_json(p)
    p.add_argument("--list", action="store_true", help="list methods, presets, problems")
    p.add_argument(
        "--config",
        default=None,
        metavar="NAME",
        help=f"configuration name or TOML file (default: {DEFAULT_CONFIG})",
    )
    options.add_db(p, of=" of --config runs")
    options.add_workers_or_scheduler(p)
    options.add_quiet(p)
    options.add_physics(p, from_config=True)
    options.add_robot(p, from_config=True)
    p.set_defaults(func=optimize_command)


def optimize_command(args: argparse.Namespace) -> int:
    """A synthetic problem with ``--problem`` (or ``--list``), else a configuration."""
    if args.problem is not None or args.list:
        if args.config is not None:
            return fail("--config and --problem exclude each other")
        for key, value in SYNTHETIC_DEFAULTS.items():
            if getattr(args, key) is None:
                setattr(args, key, value)
        return synthetic_command(args)
    given = [f"--{k}" for k in ("method", "dim") if getattr(args, k) is not None]
    given += ["--set"] if args.settings else []
    given += ["--preset"] if args.preset is not None else []
    if given:
        return fail(
            f"{', '.join(given)} apply to --problem; a configuration sets its "
            "optimizer in its TOML file (copy one: gaitopt configs)"
        )
    return config_command(args)


def _fail(message: str) -> int:
    return fail(message, prog="gaitopt optimize")


def synthetic_command(args: argparse.Namespace) -> int:
    """``gaitopt optimize --problem NAME``: the optimiser on a synthetic problem."""
    from gaitopt.optim.evaluate import optimize_problem

    if args.list:
        for m in registry.methods():
            presets = registry.presets(m)
            extra = f" (presets: {', '.join(presets)})" if presets else ""
            print(f"{m}: {registry.describe(m)}{extra}")
        print(f"problems: {', '.join(problem_names())}")
        return 0
    if args.problem is None:
        return _fail("--problem is required (optimising the simulated gait is not available yet)")
    if args.problem not in problem_names():
        return _fail(unknown_name("problem", args.problem, problem_names()))
    if args.dim < 1:
        return _fail(f"--dim must be >= 1, got {args.dim}")
    if args.trials < 1:
        return _fail(f"--trials must be >= 1, got {args.trials}")
    if args.seed < 0:
        return _fail(f"--seed must be >= 0, got {args.seed}")
    if args.problem.startswith("rosenbrock") and args.dim < 2:
        return _fail("rosenbrock needs --dim >= 2")
    try:
        result = optimize_problem(
            args.problem,
            n_dims=args.dim,
            method=args.method,
            preset=args.preset,
            trials=args.trials,
            seed=args.seed,
            **dict(args.settings),
        )
    except MissingExtraError as exc:
        return _fail(str(exc))
    except KeyError as exc:
        return _fail(str(exc.args[0]) if exc.args else repr(exc))
    except (ValueError, TypeError) as exc:
        return _fail(str(exc))
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"{args.method}{' ' + args.preset if args.preset else ''} on {args.problem} "
            f"(N={args.dim}, seed {args.seed}): {result['trials']} trials, "
            f"noise-free value of the recommendation {result['best_value']:.4f} "
            f"(start {result['start_value']:.4f})"
        )
        print(_estimate_line(result))
        print("best_x = " + " ".join(f"{v:.4f}" for v in result["best_x"]))
    return 0


def _estimate_line(result: dict) -> str:
    """What the optimiser itself believes its recommendation is worth, and how sure it is."""
    mean, se, n = result["mean_value"], result["std_error"], result["n_samples"]
    if mean is None:
        return "its own estimate: none (the recommendation was never evaluated)"
    error = "" if se is None else f" +/- {se:.4f} (standard error)"
    return f"its own estimate: {mean:.4f}{error} over {n} trials"


@guarded
def config_command(args: argparse.Namespace) -> int:
    """``gaitopt optimize --config NAME``: one episode, then the best parameters."""
    group = cfg.resolve(DEFAULT_CONFIG if args.config is None else args.config)
    if len(group.configurations) != 1:
        names = ", ".join(c.name for c in group.configurations)
        raise cfg.ConfigError(f"{group.name!r} holds several configurations; pick one: {names}")
    overrides = {
        "budget_trials": args.trials,
        "seed": args.seed,
        "episodes": 1,
        "physics_steps_per_tick": args.physics_steps_per_tick,
        "robot": robot_override(args),
    }
    [plan] = plans(group, search_only=True, overrides=overrides)
    if plan.config.is_reference:
        raise cfg.ConfigError(f"{plan.config.name!r} runs no search; use gaitopt experiment")
    execute([plan], args, plan.run)
    with open_store(args.db) as store:
        best = store.episode_best(plan.run, 0)
        search = store.search_trials(plan.run, 0)
    assert best is not None
    trials = len(search)
    x, mean, samples = best
    params = plan.objective.physical(x)
    top = max(search.values(), key=lambda r: (r.fitness, -(r.trial_index or 0)), default=None)
    start = _start_gait(plan)
    below = start is not None and mean is not None and mean < start[0]
    if args.json:
        print(
            json.dumps(
                {
                    "run": plan.run,
                    "db": str(args.db),
                    "trials": trials,
                    "best": {"x": x, "mean_fitness": mean, "samples": samples, "params": params},
                    "best_trial": None
                    if top is None
                    else {"trial": shown(top.trial_index or 0), "fitness": top.fitness},
                    "start": None
                    if start is None
                    else {"mean_fitness": start[0], "samples": start[1]},
                    "below_start": below,
                },
                indent=2,
            )
        )
        return 0
    print(f"run {plan.run!r}, episode {shown(0)}: {trials} trials in {args.db}")
    what, column = ("vector", "") if params is None else ("gait", " (the table's start column)")
    mean_text = "n/a" if mean is None else f"{mean:.3f}"
    print(
        f"recommended {what} (the result): mean fitness {mean_text} over its {samples} trials; "
        f"its {'values' if params is None else 'parameters'} below"
    )
    if top is not None:
        print(
            f"best single trial: {top.fitness:.3f} (trial {shown(top.trial_index or 0)}, the "
            f"progress line's 'best trial'): one trial; a {what}'s worth is its mean"
        )
    if start is None:
        print(f"start {what}: none to compare with")
    else:
        print(
            f"start {what}{column}: mean fitness {start[0]:.3f} over {start[1]} trials with "
            "seeds of their own (run now to compare, not stored)"
        )
    if below:
        assert start is not None and mean is not None
        print(
            f"warning: the recommended {what} scores below the start {what} ({mean:.3f} < "
            f"{start[0]:.3f}): {trials} trials were too few for {plan.config.name} to improve "
            f"on it; keep the start {what}, or give more --trials"
        )
    if params is None:
        print("x = " + ", ".join(f"{v:.4f}" for v in x))
    else:
        print(params_table(params, plan.config.parameter_set, base_gait(plan.config)))
    return 0


START_TRIALS = 3
"""Trials of the start gait ``gaitopt optimize`` runs to compare its result with."""


def _start_gait(plan: RunPlan) -> tuple[float, int] | None:
    """The start gait's mean fitness over :data:`START_TRIALS` trials (seeds of their
    own stream, so the same every time; not stored), and their number.

    The start gait is the parameter table's ``start`` column: the hand-tuned gait (a
    declared space's defaults), also for an optimiser that starts at random (PSO's
    swarm); None where there is none.
    """
    from gaitopt.experiments import seeds
    from gaitopt.experiments.objectives import start_vector

    config = plan.config
    start = "defaults" if config.space is not None else "hand-tuned"
    x0 = start_vector(dataclasses.replace(config, start=start))
    if x0 is None:
        return None
    values = [
        float(
            plan.objective(x0, seeds.start_seed(plan.config.seed, plan.config.name, r))["fitness"]
        )
        for r in range(START_TRIALS)
    ]
    return sum(values) / len(values), len(values)
