"""Names a user types (problems, methods, presets, fields of a TOML file): the message
for one that is not known, with the nearest known name where one is close.

    >>> unknown("problem", "cliff-elipse", ["cliff", "cliff-ellipse"])
    "unknown problem 'cliff-elipse' (did you mean 'cliff-ellipse'?); known: cliff, cliff-ellipse"
    >>> unknown("robot", "nao", ["jupp", "standin"])
    "unknown robot 'nao'; known: jupp, standin"
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

CLOSE_ENOUGH = 0.8
"""How alike (difflib's ratio, 0 to 1) a known name must be to be offered: one or two
letters off in a name of eight or more."""


def closest(name: object, known: Iterable[str]) -> str | None:
    """The known name nearest ``name``, ignoring case: the one known name that is
    ``name`` with a unit added (``budget`` -> ``budget_trials``, ``duration`` ->
    ``duration_s``), else the nearest spelling if close (:data:`CLOSE_ENOUGH`); None
    otherwise (and for a ``name`` that is not a string)."""
    if not isinstance(name, str) or not name:
        return None
    by_folded = {k.lower(): k for k in known}
    folded = name.lower()
    with_unit = [k for k in by_folded if k.startswith(folded + "_")]
    if len(with_unit) == 1:
        return by_folded[with_unit[0]]
    match = difflib.get_close_matches(folded, list(by_folded), n=1, cutoff=CLOSE_ENOUGH)
    return by_folded[match[0]] if match else None


def unknown(kind: str, name: object, known: Iterable[str], *, suffix: str = "") -> str:
    """``unknown KIND 'NAME'; known: A, B, ...`` with `` (did you mean 'X'?)`` after the
    name where a known one is close; ``suffix`` (e.g. `` for method 'pso'``) follows the
    name. ``known`` is listed in the order given."""
    known = list(known)
    near = closest(name, known)
    hint = f" (did you mean {near!r}?)" if near is not None else ""
    return f"unknown {kind} {name!r}{suffix}{hint}; known: {', '.join(known) or 'none'}"
