"""What a command says on stderr while it works, for a person at a terminal.

A command whose work takes long enough to wonder about (``gaitopt findings`` reading
the whole study, ``gaitopt export`` compressing an archive) names each step as it
begins, but only where stderr is a terminal: into a file or a pipe (a script, CI,
``docs/make_reproduction.py``) it writes its result and nothing else.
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
