"""What the subcommands share: argparse ``type=`` converters and the one-line usage error.

Bad input to any ``gaitopt`` command is one line on stderr and exit code
:data:`EXIT_USAGE`, never a traceback.
"""

from __future__ import annotations

import argparse
import sys

EXIT_USAGE = 2
"""Exit code for bad input."""


def fail(message: str, prog: str = "gaitopt") -> int:
    """Print ``prog: error: message`` on stderr; returns :data:`EXIT_USAGE`."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    return EXIT_USAGE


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


def physics_steps_per_tick(text: str) -> int:
    """Physics steps per 83 Hz control tick: an integer in [1, 24] (3: 4.016 ms)."""
    from gaitopt.sim import jupp

    value = _int_at_least(text, 1, "a whole number of physics steps per tick, at least 1")
    if value > jupp.MAX_PHYSICS_STEPS_PER_TICK:
        raise argparse.ArgumentTypeError(
            f"expected at most {jupp.MAX_PHYSICS_STEPS_PER_TICK} physics steps per tick "
            f"(a {1000 * jupp.physics_timestep_s(jupp.MAX_PHYSICS_STEPS_PER_TICK):.2f} ms "
            f"timestep), got {value}"
        )
    return value
