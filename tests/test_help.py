"""Every option of every subcommand says what it does; --help defines E, K and R."""

from __future__ import annotations

import argparse
import re
from collections.abc import Iterator

import pytest

from gaitopt.cli import build_parser, main


def _parsers(
    parser: argparse.ArgumentParser, path: tuple[str, ...] = ()
) -> Iterator[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, (*path, name))


def test_every_option_and_argument_of_every_subcommand_has_help():
    missing = [
        f"gaitopt {' '.join(path)} {'/'.join(a.option_strings) or a.dest}"
        for path, parser in _parsers(build_parser())
        for a in parser._actions
        if not isinstance(a, argparse._SubParsersAction)
        and not (a.help and a.help.strip() and a.help != argparse.SUPPRESS)
    ]
    assert missing == []


def test_the_walk_finds_every_subcommand():  # the test above could pass on nothing
    paths = {" ".join(p) for p, _ in _parsers(build_parser())}
    assert {"walk", "ablation", "params", "status", "export", "robot record"} <= paths


@pytest.mark.parametrize("command", ["experiment", "optimize", "robot start"])
def test_help_says_what_e_k_and_r_are(command, capsys):
    try:
        code = main([*command.split(), "--help"])
    except SystemExit as exc:  # argparse's own exit, where main lets it through
        code = exc.code
    assert code in (0, None)
    text = " ".join(capsys.readouterr().out.split())
    if command != "experiment":
        assert not re.search(r"\b[EKR]\b", text), "E, K or R used without their meaning"
        return
    for letter, meaning in [("E", "episodes"), ("K", "best"), ("R", "re-evaluat")]:
        assert re.search(rf"\b{letter}\b[^.;]*?{meaning}", text), (letter, text)
