"""The kinematic interface ("abstract leg", Sec. IV) and its map to joint angles.

Per leg the gait speaks of:

- ``extension`` gamma in [0, 1): 0 is the straight leg; the hip-to-ankle distance is
  ``(1 - gamma) * leg_length``. With thigh and shank of equal length the half knee
  bend is ``alpha = acos(1 - gamma)``.
- ``leg_roll`` (rad, positive moves the foot *outwards*, mirrored per leg),
  ``leg_pitch`` (rad, positive swings the foot *forwards*), ``leg_yaw`` (rad,
  positive turns the toes outwards): the angle of the hip-to-ankle line.
- ``foot_roll`` (rad, positive tilts the sole's outer edge up... i.e. the foot turns
  outwards as the leg does) and ``foot_pitch`` (rad, positive lifts the toes), both
  relative to the trunk: with both at zero the sole stays parallel to the trunk.

Joint angles follow the MJCF axes (see :mod:`gaitopt.robots.jupp`): pitch about +y
(positive swings a leg backwards), roll about +x, yaw about +z, knee positive bent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gaitopt.gait.scalar import clamp


@dataclass(frozen=True)
class LegPose:
    """One leg in interface coordinates (see the module docstring for signs)."""

    extension: float = 0.0
    leg_roll: float = 0.0
    leg_pitch: float = 0.0
    leg_yaw: float = 0.0
    foot_roll: float = 0.0
    foot_pitch: float = 0.0


@dataclass(frozen=True)
class LegJoints:
    """One leg's six joint angles (rad), MJCF conventions."""

    hip_yaw: float
    hip_roll: float
    hip_pitch: float
    knee: float
    ankle_pitch: float
    ankle_roll: float


MAX_EXTENSION = 0.95
"""The interface refuses a fully folded leg (knee near 180 deg)."""


def leg_to_joints(
    extension: float,
    leg_roll: float,
    leg_pitch: float,
    leg_yaw: float,
    foot_roll: float,
    foot_pitch: float,
    leg_sign: int,
) -> tuple[float, float, float, float, float, float]:
    """Interface -> joint angles (hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll).

    Plain floats in and out: this runs every control tick. ``extension`` is clipped
    to [0, MAX_EXTENSION].
    """
    gamma = clamp(extension, 0.0, MAX_EXTENSION)
    alpha = math.acos(1.0 - gamma)
    mirror = -leg_sign  # +1 for the left leg: its outward roll is a positive x rotation
    return (
        mirror * leg_yaw,
        mirror * leg_roll,
        -(leg_pitch + alpha),
        2.0 * alpha,
        leg_pitch - alpha - foot_pitch,
        mirror * (foot_roll - leg_roll),
    )


def pose_to_joints(pose: LegPose, leg_sign: int) -> LegJoints:
    """:func:`leg_to_joints` on a :class:`LegPose`."""
    return LegJoints(
        *leg_to_joints(
            pose.extension,
            pose.leg_roll,
            pose.leg_pitch,
            pose.leg_yaw,
            pose.foot_roll,
            pose.foot_pitch,
            leg_sign,
        )
    )


def joints_to_pose(joints: LegJoints, leg_sign: int) -> LegPose:
    """Joint angles -> interface; the inverse of :func:`pose_to_joints` for knee >= 0."""
    mirror = -leg_sign
    alpha = 0.5 * joints.knee
    leg_pitch = -joints.hip_pitch - alpha
    leg_roll = mirror * joints.hip_roll
    return LegPose(
        extension=1.0 - math.cos(alpha),
        leg_roll=leg_roll,
        leg_pitch=leg_pitch,
        leg_yaw=mirror * joints.hip_yaw,
        foot_roll=leg_roll + mirror * joints.ankle_roll,
        foot_pitch=leg_pitch - alpha - joints.ankle_pitch,
    )
