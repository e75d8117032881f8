"""Fig. 1 from a real simulated trial: the trunk phase with and without the reset.

Two trials of the same gait and seed, one with the phase reset and one without,
are traced tick by tick. Besides the trunk phase itself, the figure shows its
offset from the free-running clock, ``unwrap(phi_Trunk) - 2 pi psi t``: zero
without the reset, and a step of Delta_Reset spread over T_Trans after every foot
contact with it (Sec. V-B).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class PhaseTrace:
    """The trunk phase of one trial, shape (n,) each, and its contacts and resets.

    Attributes:
        time_s: time of each control tick.
        phase_rad: the trunk phase in [-pi, pi).
        offset_rad: unwrapped phase minus the free-running clock 2 pi psi t.
        contacts: (t, leg sign, leg phase) of each detected heel strike.
        resets: (t, leg sign, Delta_Reset) of each reset (none without the reset).
        outcome: the trial's outcome.
    """

    time_s: np.ndarray
    phase_rad: np.ndarray
    offset_rad: np.ndarray
    contacts: tuple[tuple[float, int, float], ...]
    resets: tuple[tuple[float, int, float], ...]
    outcome: Any


@dataclass(frozen=True)
class PhaseResetTraces:
    """What Fig. 1 draws: the same gait and seed with and without the reset."""

    with_reset: PhaseTrace
    without_reset: PhaseTrace
    psi_hz: float
    t_trans_s: float
    phi_reset_rad: float
    seed: int


def _trace(params: Any, settings: Any, seed: int) -> PhaseTrace:
    from gaitopt.sim.trial import TrialTrace, run_trial

    trace = TrialTrace()
    outcome = run_trial(params, settings, seed, trace=trace)
    t = np.asarray(trace.time_s, dtype=float)
    phase = np.asarray(trace.trunk_phase_rad, dtype=float)
    free = 2.0 * math.pi * params.psi * t
    offset = np.unwrap(phase) - free
    if offset.size:
        offset -= 2.0 * math.pi * np.round(offset[0] / (2.0 * math.pi))  # start near 0
    return PhaseTrace(t, phase, offset, tuple(trace.contacts), tuple(trace.resets), outcome)


def phase_reset_traces(
    params: Any, settings: Any, seed: int, *, duration_s: float = 8.0
) -> PhaseResetTraces:
    """Trace ``duration_s`` of the gait with and without the phase reset.

    Args:
        params: ``GaitParams`` (physical units).
        settings: ``TrialDefinition``; its ``phase_reset``, time limit and d_exp are
            replaced (the trials run ``duration_s`` unless the robot falls).
        seed: the seed of both trials.
        duration_s: simulated time of each.
    """
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration_s}")
    # the whole duration is walked: a short d_exp does not end the trace early
    common = {"time_limit_s": duration_s, "d_exp_m": max(settings.d_exp_m, 1000.0)}
    on = dataclasses.replace(settings, phase_reset=True, **common)
    off = dataclasses.replace(settings, phase_reset=False, **common)
    return PhaseResetTraces(
        _trace(params, on, seed),
        _trace(params, off, seed),
        float(params.psi),
        float(params.t_trans),
        float(params.phi_reset),
        seed,
    )


def largest_reset(
    trace: PhaseTrace, start_s: float = -math.inf, end_s: float = math.inf
) -> tuple[float, int, float] | None:
    """The reset with the largest |Delta| between ``start_s`` and ``end_s`` (None: none)."""
    inside = [r for r in trace.resets if start_s <= r[0] <= end_s]
    if not inside:
        return None
    return max(inside, key=lambda r: abs(r[2]))
