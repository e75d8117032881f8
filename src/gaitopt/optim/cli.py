"""``gaitopt optimize``: one optimiser on a synthetic problem (argument wiring only).

    gaitopt optimize --problem cliff --dim 8 --method pgrl --preset pgrl2 \
        --trials 1000 --seed 0 --json

Without ``--problem`` the same command runs a configuration on the simulated robot
(:mod:`gaitopt.experiments.cli` extends this parser). Bad input gives one line on
stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import types
from typing import Any, NoReturn

from gaitopt import limits
from gaitopt.argtypes import EXIT_USAGE, fail, ranged
from gaitopt.argtypes import seed as seed_type
from gaitopt.optim import registry
from gaitopt.optim.peers import MissingExtraError
from gaitopt.optim.problems import problem_names


def _one_line_error(parser: argparse.ArgumentParser, message: str) -> NoReturn:
    """Argument errors as one line on stderr, exit code 2 (no usage dump)."""
    parser.exit(EXIT_USAGE, f"{parser.prog}: error: {message}\n")


def _setting(text: str) -> tuple[str, Any]:
    key, sep, raw = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        value = json.loads(raw)
    except json.JSONDecodeError:
        try:
            value = float(raw)  # nan, inf, ...
        except ValueError:
            value = raw  # a bare string such as eta_unit=box
    if isinstance(value, float) and not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{key} must be finite, got {raw}")
    return key, value


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``optimize`` on the top-level ``gaitopt`` subparsers."""
    p = subparsers.add_parser(
        "optimize",
        help="one optimisation episode: on the simulated robot, or on a synthetic --problem",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--problem", help=f"synthetic problem: {', '.join(problem_names())}")
    p.add_argument(
        "--dim",
        type=ranged(limits.DIMENSIONS),
        default=8,
        help="N, dimensions of the problem (default 8)",
    )
    p.add_argument("--method", default="pgrl", help=f"{', '.join(registry.methods())}")
    p.add_argument("--preset", help="a preset of the method (see --list)")
    p.add_argument(
        "--trials", type=ranged(limits.TRIALS), default=1000, help="trial budget (default 1000)"
    )
    p.add_argument("--seed", type=seed_type, default=0, help="seeds the optimiser and the noise")
    p.add_argument(
        "--set",
        dest="settings",
        type=_setting,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a setting, e.g. --set eta_min=0.2 --set eta_unit=box",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--list", action="store_true", help="list methods, presets, problems")
    p.error = types.MethodType(_one_line_error, p)  # type: ignore[method-assign]
    p.set_defaults(func=cmd_optimize)
    return p


def _fail(message: str) -> int:
    return fail(message, prog="gaitopt optimize")


def cmd_optimize(args: argparse.Namespace) -> int:
    """Run the command; returns the exit code."""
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
        return _fail(f"unknown problem {args.problem!r}; known: {', '.join(problem_names())}")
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
