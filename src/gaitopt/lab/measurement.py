"""What a trial on the robot gave: a measurement or a tracked trial, and its checks.

Two ways to report a trial (``gaitopt robot record``, or a driver's return value):

- :class:`Measurement`: distance (m) and time (s) measured by hand, and whether the
  robot fell;
- :class:`TrackedTrial`: a tracker's positions (:mod:`gaitopt.lab.track`), from which
  the distance on the ideal straight line and the time are computed.

Both become a checked :class:`Measurement` and then the outcome dict that the store
keeps, with the fitness of Sec. VI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from gaitopt import limits
from gaitopt.fitness import fitness
from gaitopt.lab.track import Projection, Track

DISTANCE_TOLERANCE = 1e-9
"""A recorded distance may exceed d_exp by this fraction (rounding), no more."""


class RecordError(ValueError):
    """A record that contradicts the request or cannot be true; nothing was stored."""


@dataclass(frozen=True)
class Measurement:
    """One trial measured by hand.

    Attributes:
        distance_m: distance walked towards the goal (m), >= 0.
        time_s: duration of the trial (s), > 0.
        fell: the robot fell before d_exp.
        top_speed_mps: the top speed, if known (a track gives it).
    """

    distance_m: float
    time_s: float
    fell: bool = False
    top_speed_mps: float | None = None


@dataclass(frozen=True)
class TrackedTrial:
    """One trial recorded by a position tracker.

    Attributes:
        track: the trunk's positions.
        fell: the robot fell (a track does not tell).
    """

    track: Track
    fell: bool = False


TrialResult = Measurement | TrackedTrial


def check_measurement(m: Measurement) -> None:
    """Raise :class:`RecordError` for values no trial can have (before any run is read)."""
    for name in ("distance_m", "time_s"):
        value = getattr(m, name)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise RecordError(f"{name} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise RecordError(f"{name} must be a finite number, got {value!r}")
    if m.distance_m < 0.0:
        raise RecordError(f"the distance cannot be negative, got {m.distance_m:g} m")
    if m.time_s <= 0.0:
        raise RecordError(f"the time must be positive, got {m.time_s:g} s")
    why = limits.MEASURED_TIME_S.problem(m.time_s)
    if why is not None:
        raise RecordError(f"the time of a trial {why} (seconds)")


def check_against_run(m: Measurement, *, d_exp_m: float, v_max_mps: float) -> None:
    """Raise :class:`RecordError` for a measurement that contradicts the run's settings."""
    check_measurement(m)
    if m.distance_m > d_exp_m * (1.0 + DISTANCE_TOLERANCE):
        raise RecordError(
            f"a distance of {m.distance_m:g} m is beyond this run's d_exp = {d_exp_m:g} m, "
            "where every trial ends; record at most d_exp (and check the units: metres)"
        )
    speed = m.distance_m / m.time_s
    if speed > v_max_mps:
        raise RecordError(
            f"{m.distance_m:g} m in {m.time_s:g} s is {speed:.3g} m/s, faster than "
            f"v_max = {v_max_mps:g} m/s, which the fitness assumes is never exceeded; "
            "check the units (metres, seconds)"
        )
    if m.fell and m.distance_m >= d_exp_m:
        raise RecordError(
            f"--fell with a distance of {m.distance_m:g} m: a trial ends when the robot "
            f"reaches d_exp = {d_exp_m:g} m, so it cannot have fallen before; record the "
            "distance where it fell, or leave out --fell"
        )


def from_projection(p: Projection, *, fell: bool) -> Measurement:
    """The measurement of a projected track; ``fell`` must not contradict it."""
    if fell and p.reached:
        raise RecordError(
            "--fell, but the track reaches d_exp on the straight line, where the trial "
            "ends; leave out --fell, or cut the track where the robot fell"
        )
    return Measurement(p.distance_m, p.time_s, fell, p.top_speed_mps)


def outcome(m: Measurement, *, d_exp_m: float, v_max_mps: float) -> dict[str, Any]:
    """The outcome dict the store keeps (the columns of ``gaitopt.columns.OUTCOME``)."""
    reached = m.distance_m >= d_exp_m
    return {
        "fitness": fitness(m.distance_m, m.time_s, d_exp_m, v_max_mps),
        "distance_m": float(m.distance_m),
        "time_s": float(m.time_s),
        "fell": bool(m.fell),
        "reached": reached,
        "reason": "reached" if reached else ("fell" if m.fell else "stopped"),
        "speed_mps": float(m.distance_m / m.time_s),
        "top_speed_mps": m.top_speed_mps,
    }
