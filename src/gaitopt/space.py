"""A parameter space declared by the user: the parameters of their own walk engine.

A configuration may declare its parameters itself (``[[configuration.parameter]]``
tables) instead of choosing a set of Table I (:mod:`gaitopt.params`). Each declared
parameter has a name, a unit, a range, a default (the start of the search), and
optionally ``log`` (searched on a log scale) or ``fixed`` (sent with every trial, not
searched). Optimisers see only the searched parameters, each mapped from its range
to [0, 1], linearly or logarithmically.

A space whose names are all names of Table I, in Table I's units and inside its
ranges, can also be walked by the simulated robot (:meth:`ParameterSpace.gait`);
any other space only by the team's own robot.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt import columns
from gaitopt import params as gait_params

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
"""A parameter's name: an ASCII identifier (a CSV column, a Python name, a JSON key)."""

RESERVED_NAMES = columns.EXPORT_NAMES
"""Columns of ``gaitopt export`` besides the parameters: no parameter may take one
(tests/experiments/test_reevaluate.py checks this against an export's columns)."""


@dataclass(frozen=True)
class DeclaredParameter:
    """One parameter of a user's walk engine.

    Attributes:
        name: an ASCII identifier, unique in its space.
        unit: the physical unit of ``low``, ``high``, ``default`` and ``fixed`` (free text).
        low, high: the range searched (and the limits of what is sent), low < high.
        default: the start of the search, inside the range.
        log: searched on a log scale (needs low > 0).
        fixed: if set, the value sent with every trial; the parameter is not searched.
    """

    name: str
    unit: str
    low: float
    high: float
    default: float
    log: bool = False
    fixed: float | None = None

    def __post_init__(self) -> None:
        check_parameter(self)

    @property
    def searched(self) -> bool:
        return self.fixed is None

    def to_unit(self, value: float) -> float:
        """Physical value -> [0, 1] (linear, or in log(value) for a log parameter)."""
        if self.log:
            return math.log(value / self.low) / math.log(self.high / self.low)
        return (value - self.low) / (self.high - self.low)

    def to_physical(self, u: float) -> float:
        """[0, 1] -> physical value, clamped into [low, high] against rounding."""
        if self.log:
            value = self.low * (self.high / self.low) ** u
        else:
            value = self.low + u * (self.high - self.low)
        return min(max(value, self.low), self.high)


def _check_number(p: DeclaredParameter, field: str) -> None:
    value = getattr(p, field)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{p.name}: {field} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{p.name}: {field} must be a finite number, got {value!r}")


def check_parameter(p: DeclaredParameter) -> None:
    """Raise ``ValueError`` naming the field (``low``, ``default``, ...) that is wrong."""
    if not isinstance(p.name, str) or not NAME.fullmatch(p.name):
        raise ValueError(f"name {p.name!r}: use letters, digits and '_', not starting with a digit")
    if p.name in RESERVED_NAMES:
        raise ValueError(f"name {p.name!r} is a column of gaitopt export; choose another")
    if not isinstance(p.unit, str) or "\n" in p.unit:
        raise ValueError(f'{p.name}: unit must be a one-line string ("1" for none)')
    for field in ("low", "high"):
        _check_number(p, field)
    if not p.low < p.high:
        raise ValueError(f"{p.name}: low must be < high, got low = {p.low:g}, high = {p.high:g}")
    if not isinstance(p.log, bool):
        raise ValueError(f"{p.name}: log must be true or false, got {p.log!r}")
    if p.log and p.low <= 0:
        raise ValueError(f"{p.name}: log = true needs low > 0, got low = {p.low:g}")
    if p.fixed is not None:
        if isinstance(p.fixed, bool) or not isinstance(p.fixed, int | float):
            raise ValueError(f"{p.name}: fixed must be a number, got {p.fixed!r}")
        if not math.isfinite(p.fixed) or not p.low <= p.fixed <= p.high:
            raise ValueError(
                f"{p.name}: fixed = {p.fixed!r} is not a number inside [low, high] = "
                f"[{p.low:g}, {p.high:g}]"
            )
    _check_number(p, "default")  # after fixed: a declaration with fixed may leave it out
    if not p.low <= p.default <= p.high:
        raise ValueError(
            f"{p.name}: default = {p.default:g} is outside [low, high] = [{p.low:g}, {p.high:g}]"
        )


@dataclass(frozen=True)
class Values:
    """A trial's values of a declared space, by name, physical units.

    Like :class:`gaitopt.params.GaitParams`, ``as_dict()`` gives them by name.
    """

    items: tuple[tuple[str, float], ...]

    def as_dict(self) -> dict[str, float]:
        return dict(self.items)

    def __getitem__(self, name: str) -> float:
        return self.as_dict()[name]


@dataclass(frozen=True)
class ParameterSpace:
    """The declared parameters of one configuration, in their declared order.

    ``x``, the optimiser's vector, holds the searched parameters (``fixed`` unset) in
    that order, each normalised to [0, 1].
    """

    parameters: tuple[DeclaredParameter, ...]

    def __post_init__(self) -> None:
        if not self.parameters:
            raise ValueError("declares no parameter")
        seen: set[str] = set()
        for p in self.parameters:
            if p.name in seen:
                raise ValueError(f"parameter {p.name!r} is declared twice")
            seen.add(p.name)
        if not self.searched:
            raise ValueError("every parameter is fixed: nothing to search")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    @property
    def searched(self) -> tuple[str, ...]:
        """Names of the searched parameters, in the order of ``x``."""
        return tuple(p.name for p in self.parameters if p.searched)

    @property
    def n_dims(self) -> int:
        return len(self.searched)

    def parameter(self, name: str) -> DeclaredParameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(f"no parameter {name!r}; declared: {', '.join(self.names)}")

    def units(self) -> dict[str, str]:
        return {p.name: p.unit for p in self.parameters}

    def values(self, x: Iterable[float]) -> Values:
        """Normalised vector, shape (n_dims,), clipped into [0, 1] -> every value by name.

        Raises:
            ValueError: wrong shape, or NaN.
        """
        u = np.asarray(list(x), dtype=float)
        if u.shape != (self.n_dims,):
            raise ValueError(f"expected {self.n_dims} values, got shape {u.shape}")
        if not np.all(np.isfinite(u)):
            raise ValueError(f"parameter vector contains NaN or infinity: {u.tolist()}")
        searched = iter(np.clip(u, 0.0, 1.0))
        return Values(
            tuple(
                (p.name, p.to_physical(float(next(searched))) if p.searched else float(p.fixed))
                for p in self.parameters
            )
        )

    def start(self) -> np.ndarray:
        """The defaults of the searched parameters, normalised: shape (n_dims,)."""
        return np.array(
            [np.clip(p.to_unit(p.default), 0.0, 1.0) for p in self.parameters if p.searched]
        )

    def check_values(self, values: Mapping[str, float]) -> None:
        """Raise ``ValueError`` unless ``values`` names every parameter, each in its range."""
        if set(values) != set(self.names):
            raise ValueError(
                f"expected the values of {', '.join(self.names)}, got {', '.join(values)}"
            )
        for p in self.parameters:
            value = values[p.name]
            if not math.isfinite(value) or not p.low <= value <= p.high:
                raise ValueError(
                    f"{p.name} = {value!r} is outside its range [{p.low:g}, {p.high:g}] {p.unit}"
                )

    def not_walkable(self) -> str | None:
        """Why the simulated robot cannot walk this space, or None if it can.

        It can when every name is a parameter of Table I (``gaitopt params``), in its
        unit and inside its range; the others keep their hand-tuned values.
        """
        foreign = [p.name for p in self.parameters if p.name not in gait_params.PARAMETER_BY_NAME]
        if foreign:
            verb = "is not a parameter" if len(foreign) == 1 else "are not parameters"
            return f"{', '.join(foreign)} {verb} of the paper's gait (gaitopt params lists them)"
        for p in self.parameters:
            table = gait_params.PARAMETER_BY_NAME[p.name]
            if p.unit != table.unit:
                return f"{p.name} is in {table.unit!r} in the paper's gait, declared in {p.unit!r}"
            if p.low < table.low or p.high > table.high:
                return (
                    f"{p.name}: the range [{p.low:g}, {p.high:g}] leaves the paper's gait range "
                    f"[{table.low:g}, {table.high:g}] {table.unit}"
                )
        return None

    def gait(self, values: Values, base: gait_params.GaitParams) -> gait_params.GaitParams:
        """``base`` with the declared values put in (a walkable space only)."""
        why = self.not_walkable()
        if why is not None:
            raise ValueError(f"the simulated robot cannot walk this space: {why}")
        return base.replace(**values.as_dict())


def space_from_json(data: Mapping[str, object]) -> ParameterSpace:
    """The space of ``dataclasses.asdict(space)`` as stored (JSON). Raises ValueError."""
    try:
        rows: Any = data["parameters"]
        return ParameterSpace(tuple(DeclaredParameter(**dict(row)) for row in rows))
    except (KeyError, TypeError) as exc:
        raise ValueError(f"not a declared parameter space: {exc!r}") from None
