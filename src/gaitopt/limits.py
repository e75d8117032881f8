"""The physically sensible range of every number a user gives, in one place.

The command line (``gaitopt.cli.argtypes``) and the TOML files
(``gaitopt.experiments.config``) check against the same ranges, and the message
names the range, so a typing error (``--time 1e300``, ``d_exp_m = nan``) is one
line before anything runs. The bounds keep any single command from running for
days by accident: a trial is at most :data:`TIME_LIMIT_S` of simulated time, an
episode at most :data:`TRIALS` trials.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gaitopt import physics


@dataclass(frozen=True)
class Range:
    """Allowed values ``low <= v <= high`` (``low < v`` with ``low_open``), finite.

    Attributes:
        low, high: the bounds, in ``unit``.
        unit: shown in messages ("m", "s", "" for counts).
        low_open: the lower bound itself is not allowed (a time limit of 0 s).
        integer: only whole numbers.
    """

    low: float
    high: float
    unit: str = ""
    low_open: bool = False
    integer: bool = False

    def text(self) -> str:
        """``(0, 600] s``, ``[1, 100000]``."""
        unit = f" {self.unit}" if self.unit else ""
        low, high = (_number(v, self.integer) for v in (self.low, self.high))
        return f"{'(' if self.low_open else '['}{low}, {high}]{unit}"

    def problem(self, value: float) -> str | None:
        """Why ``value`` is refused, or None if it is allowed."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"must be a number in {self.text()}, got {value!r}"
        if not math.isfinite(value):
            return f"must be a finite number in {self.text()}, got {value!r}"
        if self.integer and value != int(value):
            return f"must be a whole number in {self.text()}, got {value!r}"
        too_low = value <= self.low if self.low_open else value < self.low
        if too_low or value > self.high:
            return f"must be in {self.text()}, got {_number(value, self.integer)}"
        return None

    def check(self, value: float, name: str) -> float:
        """``value`` if allowed; else ``ValueError("NAME must be in ...")``."""
        why = self.problem(value)
        if why is not None:
            raise ValueError(f"{name} {why}")
        return value


def _number(value: float, integer: bool) -> str:
    """``5``, ``9223372036854775807`` (integers exactly), ``0.5``, ``1e+300``."""
    return str(int(value)) if integer else f"{value:g}"


D_EXP_M = Range(0.0, 100.0, "m", low_open=True)
"""The distance of a trial: a field or a simulated floor, never more than 100 m."""

TIME_LIMIT_S = Range(0.0, 600.0, "s", low_open=True)
"""Simulated time of one trial (60 s by default; a 4.5 m walk takes about 20 s)."""

MEASURED_TIME_S = Range(0.0, 3600.0, "s", low_open=True)
"""A trial timed on a real robot (``gaitopt robot record --time``)."""

SEED = Range(0, 2**63 - 1, integer=True)
"""Seeds are stored as SQLite integers (64-bit signed)."""

TRIALS = Range(1, 100_000, integer=True)
"""Trials of one episode (the paper: 1000)."""

EPISODES = Range(1, 1000, integer=True)
TOP_K = Range(1, 1000, integer=True)
REEVALS = Range(1, 1000, integer=True)
DIMENSIONS = Range(1, 1000, integer=True)
"""Dimensions of a synthetic problem."""

WORKERS = Range(1, 4096, integer=True)
SEEDS = Range(1, 100_000, integer=True)
"""How many seeds ``gaitopt ablation`` runs per variant."""

HEADING_DEG = Range(-360.0, 360.0, "deg")
SIM_SECONDS = Range(0.0, 3600.0, "s", low_open=True)
"""Simulated time of one ``gaitopt bench`` throughput run."""

REPEATS = Range(1, 1000, integer=True)
EPISODE_TRIALS = Range(0, 100_000, integer=True)
"""Trials of ``gaitopt bench``'s timed episode (0 skips it)."""

PHYSICS_STEPS_PER_TICK = Range(1, physics.MAX_PHYSICS_STEPS_PER_TICK, integer=True)
"""Physics steps per control tick of the simulated robot (a trial setting)."""

FPS = Range(1.0, 120.0, "fps")
VIDEO_SECONDS = Range(0.0, 600.0, "s")
"""Film at most this much simulated time (0: the whole trial)."""
