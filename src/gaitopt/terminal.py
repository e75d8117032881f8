"""What a command says on stderr while it works, for a person at a terminal.

A command whose work takes long enough to wonder about (``gaitopt findings`` reading
the whole study, ``gaitopt export`` compressing an archive) names each step as it
begins, but only where stderr is a terminal: into a file or a pipe (a script, CI,
``docs/make_reproduction.py``) it writes its result and nothing else. Counts of trials
(:func:`count_printer`) and the progress of one long simulated trial
(:class:`TrialProgress`, ``gaitopt walk``) keep one line up to date at a terminal
and write whole lines, now and then, into a file or a pipe.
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


PROGRESS_AFTER_WALL_S = 3.0
"""A trial that has taken this much wall time shows its progress on stderr."""


class TrialProgress:
    """``on_tick`` of a trial: after :data:`PROGRESS_AFTER_WALL_S` of wall time, one
    stderr line ``walk: 12.0 of at most 60 s simulated`` kept up to date (twice a
    second) at a terminal, a whole line every 10 s into a file or a pipe; :meth:`finish`
    ends it. A short trial prints nothing.
    """

    def __init__(self, time_limit_s: float, label: str = "walk") -> None:
        import time

        self._clock = time.perf_counter
        self._start = self._clock()
        self._next = self._start + PROGRESS_AFTER_WALL_S
        self._limit = time_limit_s
        self._label = label
        self._shown = False
        self._tty = sys.stderr.isatty()

    def __call__(self, robot: object, t_s: float) -> None:
        now = self._clock()
        if now < self._next:
            return
        self._next = now + (0.5 if self._tty else 10.0)
        self._shown = True
        text = (
            f"{self._label}: {t_s:.1f} of at most {self._limit:g} s simulated "
            f"({now - self._start:.0f} s wall)"
        )
        if self._tty:
            print(f"\r{text}", end="", file=sys.stderr, flush=True)
        else:
            print(text, file=sys.stderr, flush=True)

    def finish(self) -> None:
        if self._shown and self._tty:
            print(file=sys.stderr, flush=True)
