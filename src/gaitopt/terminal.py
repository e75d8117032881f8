"""What a command says on stderr while it works, for a person at a terminal.

A command whose work takes long enough to wonder about (``gaitopt findings`` reading
the whole study, ``gaitopt export`` compressing an archive) names each step as it
begins, but only where stderr is a terminal: into a file or a pipe (a script, CI,
``docs/make_reproduction.py``) it writes its result and nothing else. The progress
line of one long simulated trial (:class:`TrialProgress`, ``gaitopt walk``) shows
wherever stderr goes, once the trial has taken a few seconds.
"""

from __future__ import annotations

import sys
from collections.abc import Callable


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


PROGRESS_AFTER_WALL_S = 3.0
"""A trial that has taken this much wall time shows its progress on stderr."""


class TrialProgress:
    """``on_tick`` of a trial: after :data:`PROGRESS_AFTER_WALL_S` of wall time, one
    stderr line ``walk: 12.0 of at most 60 s simulated`` kept up to date (twice a
    second); :meth:`finish` ends it. A short trial prints nothing.
    """

    def __init__(self, time_limit_s: float, label: str = "walk") -> None:
        import time

        self._clock = time.perf_counter
        self._start = self._clock()
        self._next = self._start + PROGRESS_AFTER_WALL_S
        self._limit = time_limit_s
        self._label = label
        self._shown = False

    def __call__(self, robot: object, t_s: float) -> None:
        now = self._clock()
        if now < self._next:
            return
        self._next = now + 0.5
        self._shown = True
        print(
            f"\r{self._label}: {t_s:.1f} of at most {self._limit:g} s simulated "
            f"({now - self._start:.0f} s wall)",
            end="",
            file=sys.stderr,
            flush=True,
        )

    def finish(self) -> None:
        if self._shown:
            print(file=sys.stderr, flush=True)
