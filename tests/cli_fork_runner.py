"""Run many ``gaitopt`` command lines quickly, each in its own process (for the sweep).

Started as ``python tests/cli_fork_runner.py``: imports ``gaitopt.cli`` once, then
reads one JSON case per line on stdin (``{"argv": [...], "cwd": DIR, "out": PREFIX}``,
optionally ``"uid"``: the user to run as, for a root that tests what others may only read)
and runs each in a forked child, as the ``gaitopt`` console script would: the child
changes into ``cwd``, writes its stdout and stderr to ``PREFIX.out`` and
``PREFIX.err``, and exits with ``main``'s code (an uncaught exception: its traceback
on stderr and exit code 1, as the interpreter does). The exit code goes back as one
JSON line per case. Forking saves the half second of imports per case.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import sys
import traceback

CASE_LIMIT_S = 60
"""A case still running after this long is killed by SIGALRM (exit code -14)."""

PRELOAD = (
    "locale",
    "gettext",
    "gaitopt.lab.session",
    "gaitopt.report.robot_plot",
    "gaitopt.optim.registry",
    "gaitopt.optim.pgrl",
    "gaitopt.experiments.export",
)


def _child(argv: list[str], cwd: str, out: str, uid: int | None) -> None:
    for fd, suffix in ((1, ".out"), (2, ".err")):
        target = os.open(out + suffix, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(target, fd)
        os.close(target)
    if uid is not None:  # run as another user (root tests what a user may only read)
        os.setgid(uid)
        os.setuid(uid)
    os.chdir(cwd)
    signal.alarm(CASE_LIMIT_S)  # a case that runs instead of refusing ends as killed
    stdin = os.open(os.devnull, os.O_RDONLY)
    os.dup2(stdin, 0)
    code = 1
    try:
        from gaitopt.cli import main

        code = main(argv)
    except SystemExit as exc:
        if exc.code is None:
            code = 0
        elif isinstance(exc.code, int):
            code = exc.code
        else:
            print(exc.code, file=sys.stderr)
            code = 1
    except BaseException:
        traceback.print_exc()
        code = 1
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def main() -> None:
    import gaitopt.cli  # noqa: F401  (imported once, before the forks)

    # what the read-only commands import lazily, for children run as a user who may
    # not read this interpreter's files
    for name in PRELOAD:
        importlib.import_module(name)

    for line in sys.stdin:
        case = json.loads(line)
        pid = os.fork()
        if pid == 0:
            _child(case["argv"], case["cwd"], case["out"], case.get("uid"))
        _, status = os.waitpid(pid, 0)
        print(json.dumps({"rc": os.waitstatus_to_exitcode(status)}), flush=True)


if __name__ == "__main__":
    main()
