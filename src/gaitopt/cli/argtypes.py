"""What the subcommands share: argparse ``type=`` converters and the one-line usage error.

Bad input to any ``gaitopt`` command is one line on stderr and exit code
:data:`EXIT_USAGE`, never a traceback. Every number an option takes is checked
against its range of :mod:`gaitopt.limits` by :func:`ranged`, and the message names
the range.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from typing import Any, NoReturn

from gaitopt import limits

EXIT_USAGE = 2
"""Exit code for bad input."""

EXIT_INTERRUPTED = 130
"""Exit code after Ctrl-C (128 + SIGINT, as the shell reports it)."""


class UsageError(Exception):
    """Bad input from the user: raised where the input is checked, printed by
    :func:`gaitopt.cli.main` as one line, exit code :data:`EXIT_USAGE`."""


def fail(message: str, prog: str = "gaitopt") -> int:
    """Print ``prog: error: message`` on stderr; returns :data:`EXIT_USAGE`."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    return EXIT_USAGE


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line (no usage dump), exit code 2.

    Subparsers made with ``add_subparsers`` are of the same class.
    """

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {' '.join(message.split())}\n")


def ranged(allowed: limits.Range) -> Callable[[str], float]:
    """An argparse ``type=``: the text as a number (int if ``allowed.integer``) in range.

    The converter carries the range as ``.range`` (the bad-input tests read it).
    """

    def convert(text: str) -> float:
        try:
            value = int(text) if allowed.integer else float(text)
        except ValueError:
            kind = "a whole number" if allowed.integer else "a number"
            raise argparse.ArgumentTypeError(
                f"expected {kind} in {allowed.text()}, got {text!r}"
            ) from None
        why = allowed.problem(value)
        if why is not None:
            raise argparse.ArgumentTypeError(why)
        return value

    convert.range = allowed  # type: ignore[attr-defined]
    convert.__name__ = "number"  # argparse names the converter in "invalid number value"
    return convert


def _int_at_least(text: str, minimum: int, expected: str) -> int:
    """``text`` as an integer >= ``minimum``; ``expected`` names it in the error."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {value}")
    return value


def positive_int(text: str) -> int:
    """An integer >= 1."""
    return _int_at_least(text, 1, "a positive integer")


def non_negative_int(text: str) -> int:
    """An integer >= 0."""
    return _int_at_least(text, 0, "an integer >= 0")


seed = ranged(limits.SEED)
"""``--seed``: an integer in [0, 2^63 - 1]."""

physics_steps_per_tick = ranged(limits.PHYSICS_STEPS_PER_TICK)
"""``--physics-steps-per-tick``: MuJoCo steps per 83 Hz control tick (3: 4.016 ms)."""


def size(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` (``640x360``) -> ``(width, height)`` in pixels."""
    width, sep, height = text.lower().partition("x")
    try:
        if not sep:
            raise ValueError
        return int(width), int(height)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT, e.g. 640x360, got {text!r}"
        ) from None


def setting(text: str) -> tuple[str, Any]:
    """``NAME=VALUE`` of an optimiser setting: the value as JSON where it parses
    (``0.2``, ``true``, ``[1, 2]``), else as a bare string (``eta_unit=box``); never
    NaN or infinite."""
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
