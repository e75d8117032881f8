"""One control tick of the gait: (time, sensors) -> 19 joint targets.

The engine holds the only state of the gait: the clock, the fade-in and the two
contact detectors. Everything else is a pure function of the leg phases and the
parameters (:mod:`.primitives`, :mod:`.kinematics`, :mod:`.feedback`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from gaitopt.gait import primitives as prim
from gaitopt.gait.clock import Clock, leg_phase, reset_target_trunk_phase
from gaitopt.gait.feedback import (
    ContactDetector,
    ContactSettings,
    RateFilter,
    gyro_foot_correction,
    step_adjustment,
)
from gaitopt.gait.kinematics import leg_to_joints
from gaitopt.params import GaitParams

LEFT, RIGHT = -1, 1
"""The leg signs Lambda."""

LEG_ROLES = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
ARM_ROLES = ("shoulder_pitch", "shoulder_roll", "elbow")
TARGET_ROLES = (
    *(f"{role}_left" for role in LEG_ROLES),
    *(f"{role}_right" for role in LEG_ROLES),
    "trunk_pitch",
    *(f"{role}_left" for role in ARM_ROLES),
    *(f"{role}_right" for role in ARM_ROLES),
)
"""The joint each of the engine's 19 targets is for, in order: a robot description
lists its actuators in this order (``RobotDescription.actuator_names``)."""


@dataclass(frozen=True)
class EngineConstants:
    """Gait-engine settings that are not optimised (hand-set for our robot).

    Attributes:
        stand_extension: leg extension gamma while standing and walking (knees bent).
        a_short: extra extension that lifts the swing leg.
        a_load: extra extension in early stance.
        trunk_pitch_rad: trunk joint angle (positive leans the torso forwards).
        shoulder_roll_rad: arms held away from the body.
        elbow_rad: elbow bend (negative bends the forearm forwards).
        shift_fade_start_s, shift_fade_s: the weight shift (and the lift) fades in
            over this time, after standing still for the start delay.
        swing_fade_s: then the leg swing fades in over this time.
        step_filter_s: time constant of the step adjustment's rate filter.
    """

    stand_extension: float = 0.10
    a_short: float = 0.08
    a_load: float = 0.02
    trunk_pitch_rad: float = 0.02
    shoulder_roll_rad: float = 0.15
    elbow_rad: float = -0.5
    shift_fade_start_s: float = 0.2
    shift_fade_s: float = 1.0
    swing_fade_s: float = 1.0
    step_filter_s: float = 0.1

    @property
    def swing_fade_start_s(self) -> float:
        return self.shift_fade_start_s + self.shift_fade_s


@dataclass(frozen=True)
class FeedbackSwitches:
    """Sec. V's two mechanisms and the step adjustment beyond it, each on or off."""

    gyro: bool = True
    phase_reset: bool = True
    step: bool = False


class Sensors(NamedTuple):
    """One control tick's readings (immutable).

    A named tuple rather than a frozen dataclass: the trial loop builds one every
    tick, and a frozen dataclass's ``__init__`` (``object.__setattr__`` per field)
    costs several times as much.

    Attributes:
        omega_roll_radps: trunk roll rate, positive tipping to the left.
        omega_pitch_radps: trunk pitch rate, positive tipping backwards.
        heel_force_left_n, heel_force_right_n: summed heel FSR forces (N).
    """

    omega_roll_radps: float = 0.0
    omega_pitch_radps: float = 0.0
    heel_force_left_n: float = 0.0
    heel_force_right_n: float = 0.0


@dataclass
class GaitEngine:
    """The clock-driven gait with gyro feedback and phase reset.

    Call :meth:`tick` once per control period; it returns the joint targets in the
    order of :data:`TARGET_ROLES`.
    """

    params: GaitParams
    constants: EngineConstants = EngineConstants()
    feedback: FeedbackSwitches = FeedbackSwitches()
    contact: ContactSettings = ContactSettings()
    clock: Clock = field(default_factory=Clock)
    time_s: float = 0.0
    contacts: list[tuple[float, int, float]] = field(default_factory=list)
    """(time, leg sign, leg phase) of every detected heel strike, reset on or off."""
    resets: list[tuple[float, int, float]] = field(default_factory=list)
    """(time, leg sign, Delta_Reset) of every phase reset."""

    def __post_init__(self) -> None:
        self._detectors = {
            LEFT: ContactDetector(self.contact),
            RIGHT: ContactDetector(self.contact),
        }
        # each leg's sign and detector, in the order the heel forces are read
        self._legs = ((LEFT, self._detectors[LEFT]), (RIGHT, self._detectors[RIGHT]))
        self._rates = RateFilter(self.constants.step_filter_s)

    def fades(self) -> tuple[float, float]:
        """(weight-shift fade, swing fade) in [0, 1] at the current time."""
        c = self.constants
        return (
            prim.ramp(self.time_s, c.shift_fade_start_s, c.shift_fade_s),
            prim.ramp(self.time_s, c.swing_fade_start_s, c.swing_fade_s),
        )

    def tick(self, sensors: Sensors, dt_s: float) -> list[float]:
        """Sense, reset the phase if a heel struck, and return targets for the next period."""
        p = self.params
        clock = self.clock
        now_s = self.time_s
        shift_fade, swing_fade = self.fades()
        walking = shift_fade >= 1.0
        if walking:
            heel_forces = (sensors.heel_force_left_n, sensors.heel_force_right_n)
            for (sign, detector), force in zip(self._legs, heel_forces, strict=True):
                phi = leg_phase(clock.phase_rad, sign)
                if detector.update(force, phi):
                    self.contacts.append((now_s, sign, phi))
                    if self.feedback.phase_reset:
                        target = reset_target_trunk_phase(p.phi_reset, sign)
                        delta = clock.reset(target, p.t_trans)
                        self.resets.append((now_s, sign, delta))
        if self.feedback.step:
            self._rates.update(sensors.omega_roll_radps, sensors.omega_pitch_radps, dt_s)
        targets = self._targets(sensors, shift_fade, swing_fade)
        clock.advance(dt_s, p.psi)
        self.time_s = now_s + dt_s
        return targets

    def _targets(self, sensors: Sensors, shift_fade: float, swing_fade: float) -> list[float]:
        """The 19 joint targets: left leg, right leg (6 each), trunk, left arm, right arm."""
        p, c = self.params, self.constants
        # the amplitudes the fades scale, the same for both legs
        a_swing = p.a_swing * swing_fade
        a_footpitch = shift_fade * p.a_footpitch
        a_arms = p.a_arms * swing_fade
        gyro = self.feedback.gyro
        step = self.feedback.step
        rates = self._rates
        phase = self.clock.phase_rad
        targets: list[float] = []
        arms: list[float] = []
        for sign in (LEFT, RIGHT):
            phi = leg_phase(phase, sign)
            sw = prim.swing(phi)
            extension = c.stand_extension + shift_fade * (
                prim.shortening(phi, c.a_short) + prim.loading(phi, c.a_load)
            )
            leg_roll = shift_fade * prim.lateral_shift(phi, p.a_shift) + p.lambda_legspread
            leg_pitch = a_swing * sw
            foot_pitch = prim.foot_pitch(
                phi,
                sw,
                a_swing,
                p.lambda_footswing,
                p.lambda_footpitch,
                a_footpitch,
                p.rho_footpitch,
            )
            if step:
                d_leg_roll, d_leg_pitch = step_adjustment(
                    rates.roll_radps,
                    rates.pitch_radps,
                    p.k_step_p,
                    p.k_step_r,
                    sign,
                    swing_fade * prim.raised_cosine_pulse(phi, -0.5 * math.pi, 2.0),
                )
                leg_roll += d_leg_roll
                leg_pitch += d_leg_pitch
            foot_roll = 0.0
            if gyro:
                d_roll, d_pitch = gyro_foot_correction(
                    sensors.omega_roll_radps, sensors.omega_pitch_radps, p.k_r, p.k_p, sign
                )
                foot_roll += d_roll
                foot_pitch += d_pitch
            targets += leg_to_joints(
                extension, leg_roll, leg_pitch, 0.0, foot_roll, foot_pitch, sign
            )
            # shoulder pitch about +y: positive swings the arm backwards
            shoulder_pitch = -prim.arm_swing(sw, a_arms)
            shoulder_roll = -sign * c.shoulder_roll_rad
            arms += (shoulder_pitch, shoulder_roll, c.elbow_rad)
        targets.append(c.trunk_pitch_rad)
        targets += arms
        return targets
