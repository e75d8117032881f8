"""The ``gaitopt`` command: argument parsing only, the work is in the library."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from gaitopt.optim import cli as optim_cli


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gaitopt", description=__doc__)
    subparsers = parser.add_subparsers(dest="command", required=True)
    optim_cli.add_parser(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
