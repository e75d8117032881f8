"""The ``gaitopt`` command: every subcommand's arguments, parsed and handed to the library.

The package is the only place that parses arguments; the work is in the layers
below. One module per subcommand or family of subcommands, each with a
``register(subparsers)`` that adds its parsers:

- :mod:`~gaitopt.cli.walk`, :mod:`~gaitopt.cli.ablation`, :mod:`~gaitopt.cli.params`,
  :mod:`~gaitopt.cli.bench`, :mod:`~gaitopt.cli.stress`: the simulated robot;
- :mod:`~gaitopt.cli.optimize`: one episode, of a configuration or on a synthetic problem;
- :mod:`~gaitopt.cli.experiment`: the paper's protocol, and the shipped configurations;
- :mod:`~gaitopt.cli.runs`: what a database holds (status, export, import, reevaluate);
- :mod:`~gaitopt.cli.robot`: ``gaitopt robot ...``, the real robot;
- :mod:`~gaitopt.cli.own_robot`: ``gaitopt robot-check FILE`` and ``--robot FILE``, a
  team's own robot;
- :mod:`~gaitopt.cli.report`: the HTML report and the findings;

and what they share: :mod:`~gaitopt.cli.options` (the option groups, each written
once), :mod:`~gaitopt.cli.argtypes` (checked converters, the one-line error) and
:mod:`~gaitopt.cli.guards` (the engine's errors as exit codes).

Every subcommand returns an exit code: 0 on success, 2 for bad input (with a
one-line message on stderr, never a traceback).
"""

from __future__ import annotations

import argparse
import os
import sqlite3
import sys
from collections.abc import Sequence

from gaitopt.cli import (
    ablation,
    bench,
    experiment,
    optimize,
    own_robot,
    params,
    report,
    robot,
    runs,
    stress,
    walk,
)
from gaitopt.cli.argtypes import EXIT_INTERRUPTED, EXIT_USAGE, OneLineParser, UsageError

EXIT_OK = 0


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
    for family in (walk, ablation, params, bench, stress, optimize, experiment, runs):
        family.register(sub)
    experiment.register_configs(sub)
    robot.register(sub)
    own_robot.register(sub)
    report.register(sub)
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
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # `gaitopt status --json | head`: the reader left. Stored results are
        # committed as they come; send the rest of the output nowhere, and exit as a
        # process stopped by SIGPIPE does (no traceback at interpreter exit either).
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE


EXIT_BROKEN_PIPE = 141
"""128 + SIGPIPE: what the shell reports for a process a closed pipe stopped."""
