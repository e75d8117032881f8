"""Seeded disturbances: what makes the fitness a random variable.

Each trial draws one :class:`TrialDisturbances` from its seed, within the sizes of
its world (:class:`gaitopt.definition.world.World`, where each size has its reason),
and this module applies the draw to the simulated robot. Backlash is in the model
itself (the servos' ``backlash_rad``), not drawn.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitopt.definition.world import World
from gaitopt.physics import LEGACY_PHYSICS_STEPS_PER_TICK
from gaitopt.sim.robot import SimRobot


@dataclass(frozen=True)
class Push:
    """A horizontal force on the trunk: start (s), duration (s), force (N), shape (3,)."""

    start_s: float
    duration_s: float
    force_n: tuple[float, float, float]


@dataclass(frozen=True)
class TrialDisturbances:
    """One trial's draw. Arrays have one entry per servo (19)."""

    gain_scale: np.ndarray
    offset_rad: np.ndarray
    friction: float
    contact_timeconst_s: float
    floor_tilt_rad: float
    floor_tilt_direction_rad: float
    pushes: tuple[Push, ...]


def sample(
    settings: World, n_servos: int, duration_s: float, rng: np.random.Generator
) -> TrialDisturbances:
    """Draw one trial's disturbances (the noise of each reading is drawn in the loop)."""
    s = settings
    gain = 1.0 + rng.uniform(-s.servo_gain_spread, s.servo_gain_spread, n_servos)
    offset = rng.normal(0.0, 1.0, n_servos) * s.servo_offset_std_rad
    friction = float(rng.uniform(*s.friction_range))
    timeconst = float(rng.uniform(*s.contact_timeconst_range_s))
    tilt = float(rng.uniform(0.0, s.floor_tilt_max_rad))
    tilt_dir = float(rng.uniform(-math.pi, math.pi))
    pushes: list[Push] = []
    if s.push_rate_hz > 0.0 and s.push_force_max_n > 0.0:
        t = float(rng.exponential(1.0 / s.push_rate_hz))
        while t < duration_s:
            angle = rng.uniform(-math.pi, math.pi)
            magnitude = rng.uniform(0.0, s.push_force_max_n)
            force = (magnitude * math.cos(angle), magnitude * math.sin(angle), 0.0)
            pushes.append(Push(t, s.push_duration_s, force))
            t += float(rng.exponential(1.0 / s.push_rate_hz))
    return TrialDisturbances(gain, offset, friction, timeconst, tilt, tilt_dir, tuple(pushes))


def apply_to_model(robot: SimRobot, dist: TrialDisturbances) -> None:
    """Set the servo gains, the floor's friction, softness and tilt for this trial.

    The tilt: MuJoCo computes the pose of a world-body geom such as the floor once,
    when the model is compiled, so a floor rotated at run time does not move in the
    physics. A tilted floor under vertical gravity is a level floor under tilted
    gravity, so the gravity vector is turned instead, by the drawn tilt about the
    drawn horizontal axis (the world x-y plane stays the floor's, 0.6 deg from
    horizontal at most). The legacy model (``LEGACY_PHYSICS_STEPS_PER_TICK`` steps per
    tick, runs stored before the timestep was a setting) keeps its rotated floor geom,
    which MuJoCo ignored: its trials stay bit-identical to those stored, without a tilt.
    """
    m = robot.model
    kp = robot.nominal_gain * dist.gain_scale
    m.actuator_gainprm[:, 0] = kp
    m.actuator_biasprm[:, :3] = robot.nominal_bias
    m.actuator_biasprm[:, 1] = -kp
    m.geom_friction[:] = robot.nominal_friction
    for g in (robot.floor_geom, *robot.sole_geoms):
        m.geom_friction[g, 0] = dist.friction
    m.geom_solref[robot.floor_geom, 0] = dist.contact_timeconst_s
    axis = (-math.sin(dist.floor_tilt_direction_rad), math.cos(dist.floor_tilt_direction_rad))
    if robot.steps_per_tick == LEGACY_PHYSICS_STEPS_PER_TICK:
        half = 0.5 * dist.floor_tilt_rad
        sin_half = math.sin(half)
        m.geom_quat[robot.floor_geom] = (
            math.cos(half),
            axis[0] * sin_half,
            axis[1] * sin_half,
            0.0,
        )
        return
    m.opt.gravity[:] = tilted_gravity(robot.nominal_gravity, dist.floor_tilt_rad, axis)


def tilted_gravity(
    gravity: np.ndarray, tilt_rad: float, axis: tuple[float, float]
) -> tuple[float, float, float]:
    """Gravity (m/s^2, shape (3,), pointing down) in the frame of a floor tilted by
    ``tilt_rad`` about the horizontal unit ``axis`` (x, y): rotated by ``-tilt_rad``
    about it (Rodrigues' formula; the axis is perpendicular to vertical gravity)."""
    g = -float(gravity[2])
    s, c = math.sin(tilt_rad), math.cos(tilt_rad)
    ax, ay = axis
    return (ay * g * s, -ax * g * s, -g * c)


def reset_model(robot: SimRobot) -> None:
    """Undo :func:`apply_to_model`: the nominal robot on a flat, level floor."""
    m = robot.model
    m.actuator_gainprm[:, 0] = robot.nominal_gain
    m.actuator_biasprm[:, :3] = robot.nominal_bias
    m.geom_friction[:] = robot.nominal_friction
    m.geom_solref[robot.floor_geom, 0] = robot.nominal_floor_timeconst_s
    m.geom_quat[robot.floor_geom] = (1.0, 0.0, 0.0, 0.0)
    m.opt.gravity[:] = robot.nominal_gravity


def push_force(pushes: tuple[Push, ...], t_s: float) -> tuple[float, float, float] | None:
    """The push acting at ``t_s``, if any."""
    for p in pushes:
        if p.start_s <= t_s < p.start_s + p.duration_s:
            return p.force_n
    return None


def push_schedule(
    pushes: tuple[Push, ...], tick_s: float, n_ticks: int
) -> dict[int, tuple[float, float, float]]:
    """``{tick: force}`` for the ticks ``k`` in ``range(n_ticks)`` that a push acts at.

    Exactly what :func:`push_force` gives at ``t = k * tick_s`` (it is called for
    every tick near a push, so rounding at a push's edges is the same), computed
    once per trial instead of once per tick. Ticks not in the dict have no push.
    """
    schedule: dict[int, tuple[float, float, float]] = {}
    for p in pushes:
        first = max(0, math.floor(p.start_s / tick_s) - 1)
        last = min(n_ticks - 1, math.ceil((p.start_s + p.duration_s) / tick_s) + 1)
        for k in range(first, last + 1):
            force = push_force(pushes, k * tick_s)
            if force is not None:
                schedule[k] = force
    return schedule
