"""Motion primitives of the open-loop gait (Sec. IV): each a function of a leg's phase.

Phase convention (per leg, ``phi`` in [-pi, pi)): the leg swings and is lifted for
``phi`` in (-pi, 0) and supports the body for ``phi`` in (0, pi); nominal touchdown
is ``phi = 0``. Signs follow :mod:`gaitopt.gait.kinematics`.
"""

from __future__ import annotations

import math

from gaitopt.gait.clock import wrap_angle
from gaitopt.gait.scalar import clamp

HALF_PI = 0.5 * math.pi


def lateral_shift(phi_rad: float, a_shift_rad: float) -> float:
    """Leg roll (rad, outwards positive) that rocks the trunk over the stance leg.

    ``-a_shift * sin(phi)``: the swing leg turns outwards and the stance leg inwards,
    which moves the hips, and the trunk above them, over the stance foot.
    """
    return -a_shift_rad * math.sin(phi_rad)


def raised_cosine_pulse(phi_rad: float, centre_rad: float, speed: float) -> float:
    """``(cos(speed*(phi - centre)) + 1) / 2`` while ``|speed*(phi - centre)| < pi``, else 0.

    A smooth bump of width ``2*pi/speed`` in phase, peak 1 at ``centre``.
    """
    x = speed * wrap_angle(phi_rad - centre_rad)
    if -math.pi < x < math.pi:
        return 0.5 * (math.cos(x) + 1.0)
    return 0.0


def shortening(phi_rad: float, a_short: float) -> float:
    """Extension added to lift the swing leg: a bump over the swing half, peak at -pi/2."""
    return a_short * raised_cosine_pulse(phi_rad, -HALF_PI, 2.0)


def loading(phi_rad: float, a_load: float) -> float:
    """Extension added in early stance (a quarter cycle after touchdown) to absorb the load."""
    return a_load * raised_cosine_pulse(phi_rad, 0.25 * math.pi, 4.0)


def swing(phi_rad: float) -> float:
    """Normalised leg swing in [-1, 1].

    During swing (``phi`` in [-pi, 0)) a sine from -1 (back) to +1 (front):
    ``sin(phi + pi/2)``; during stance a linear return from +1 to -1:
    ``1 - 2*phi/pi``. Continuous at touchdown and lift-off.
    """
    if phi_rad < 0.0:
        return math.sin(phi_rad + HALF_PI)
    return 1.0 - 2.0 * phi_rad / math.pi


def foot_pitch(
    phi_rad: float,
    swing_value: float,
    a_swing_rad: float,
    lambda_footswing: float,
    lambda_footpitch_rad: float,
    a_footpitch_rad: float,
    rho_footpitch_rad: float,
) -> float:
    """Foot pitch (rad, toes up positive) relative to the trunk.

    ``lambda_FootSwing * a_Swing * swing`` lets the foot follow part of the leg swing;
    ``lambda_FootPitch`` tilts the whole robot forwards (a flat sole then needs the
    toes up relative to the trunk); ``a_FootPitch * cos(2*phi + rho_FootPitch)``
    rocks it once per step.
    """
    return (
        lambda_footswing * a_swing_rad * swing_value
        + lambda_footpitch_rad
        + a_footpitch_rad * math.cos(2.0 * phi_rad + rho_footpitch_rad)
    )


def arm_swing(swing_value: float, a_arms_rad: float) -> float:
    """Shoulder pitch (rad, arm forwards positive): opposite to the same side's leg."""
    return -a_arms_rad * swing_value


def ramp(t_s: float, start_s: float, duration_s: float) -> float:
    """0 before ``start_s``, rising linearly to 1 over ``duration_s``, then 1."""
    if duration_s <= 0.0:
        return 1.0 if t_s >= start_s else 0.0
    return clamp((t_s - start_s) / duration_s, 0.0, 1.0)
