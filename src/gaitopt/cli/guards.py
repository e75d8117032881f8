"""The engine's expected failures as exit codes, for the commands that run or read
stored experiments (optimize, experiment, status, export, import, reevaluate, configs).

Every expected failure (unknown configuration, unreadable TOML, a database of
another schema version, a scheduler that does not answer, ...) prints one line and
exits 2, before the database is touched; a failing trial exits 1 with its
traceback, Ctrl-C 130, and both say that the trials before are stored.
"""

from __future__ import annotations

import argparse
import sqlite3
import sys
from collections.abc import Callable

from gaitopt.cli.argtypes import EXIT_INTERRUPTED, fail
from gaitopt.experiments import archive, reevaluate
from gaitopt.experiments import config as cfg
from gaitopt.experiments.engine import ReplayError, TrialError
from gaitopt.experiments.executors import ExecutorError
from gaitopt.experiments.export import ExportError
from gaitopt.experiments.store import StoreError
from gaitopt.outputs import OutputError

EXIT_TRIAL_FAILED = 1

EXPECTED = (
    cfg.ConfigError,
    StoreError,
    ExecutorError,
    ExportError,
    ReplayError,
    OutputError,
    archive.ArchiveError,
    reevaluate.ReevaluateError,
)
"""The engine's errors that are the user's input, not a fault: one line, exit 2."""


def guarded(command: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """Turn expected errors into one line and exit 2, Ctrl-C into exit 130."""

    def run(args: argparse.Namespace) -> int:
        try:
            return command(args)
        except EXPECTED as exc:
            return fail(str(exc))
        except sqlite3.DatabaseError as exc:  # damage quick_check did not see
            return fail(f"{getattr(args, 'db', '')}: damaged database ({exc}); left untouched")
        except TrialError as exc:
            print(f"gaitopt: error: {exc}", file=sys.stderr)
            print(exc.detail.rstrip(), file=sys.stderr)
            print(
                "gaitopt: the trials before it are stored; fix the cause and run the same "
                "command again to resume",
                file=sys.stderr,
            )
            return EXIT_TRIAL_FAILED
        except KeyboardInterrupt:
            print(
                "\ngaitopt: interrupted; every finished trial is stored, "
                "run the same command again to resume",
                file=sys.stderr,
            )
            return EXIT_INTERRUPTED

    return run
