"""What a command says on stderr while it works, for a person at a terminal.

A command whose work takes long enough to wonder about (``gaitopt findings`` reading
the whole study, ``gaitopt export`` compressing an archive) names each step as it
begins, but only where stderr is a terminal: into a file or a pipe (a script, CI,
``docs/make_reproduction.py``) it writes its result and nothing else.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO


def step_printer(command: str, *, quiet: bool = False) -> Callable[[str], None]:
    """A function that writes ``COMMAND: MESSAGE`` on stderr when stderr is a terminal
    and ``quiet`` is false, and does nothing otherwise."""
    shown = not quiet and sys.stderr.isatty()

    def step(message: str) -> None:
        if shown:
            print(f"{command}: {message}", file=sys.stderr, flush=True)

    return step


def counted(count: int, noun: str) -> str:
    """``1 run``, ``2 runs``: a count with its noun (English plural by ``s``)."""
    return f"{count} {noun if count == 1 else noun + 's'}"


COUNT_LOG_S = 10.0
"""Into a file or a pipe, :func:`count_printer` writes a line at most this often."""


def count_printer(label: str, stream: TextIO | None = None) -> Callable[[int, int], None]:
    """A function ``show(done, total)`` telling how far a count of trials is.

    At a terminal it keeps one line up to date (``\\r``) and ends it when ``done``
    reaches ``total``; into a file or a pipe it writes whole lines instead, the first,
    one at most every :data:`COUNT_LOG_S` seconds and the last, so that a log holds
    no carriage returns and ends with a newline.
    """
    out = stream or sys.stderr
    tty = bool(getattr(out, "isatty", lambda: False)())
    last = [-float("inf")]

    def show(done: int, total: int) -> None:
        text = f"{label}: {done}/{total} trials"
        if tty:
            print(f"\r{text}", end="\n" if done >= total else "", file=out, flush=True)
            return
        now = time.monotonic()
        if done >= total or now - last[0] >= COUNT_LOG_S:
            last[0] = now
            print(text, file=out, flush=True)

    return show
