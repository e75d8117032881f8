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


def positive_int(text: str) -> int:
    """An integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def non_negative_int(text: str) -> int:
    """An integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {value}")
    return value
