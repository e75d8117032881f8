"""The feedback mechanisms: Sec. V's gyro P-control and foot-contact sensing, and a
step adjustment beyond the paper.

Gyro signs: ``omega_roll`` is positive when the trunk tips towards the *left* and
``omega_pitch`` positive when it tips *backwards* (the negated gyro x and y readings
of the MJCF's IMU). With these, the paper's controllers read literally:

    theta_FootGyro^r = theta_Foot^r + Lambda * K^r * omega^r
    theta_FootGyro^p = theta_Foot^p + K^p * omega^p

(foot roll outwards positive, foot pitch toes up positive). Turning a foot that
stands on the ground against the trunk makes the ground push the trunk back: the
correction opposes the rotation. ``tests/sim`` checks this in the simulation.

The step adjustment (the idea of capture steps, in its simplest form: put the swing
foot where the trunk is tipping) moves the *swing* leg, not the stance foot: forwards
when the trunk tips forwards, outwards when it tips towards the swing leg's side, each
in proportion to the trunk's rate low-pass filtered over ``filter_s`` (the tipping,
not the gait's own rocking), and faded in and out with the swing (the lift's bump):

    leg_pitch += w(phi) * K_Step^p * (-omega_f^p)
    leg_roll  += w(phi) * K_Step^r * (-Lambda) * omega_f^r

(leg pitch forwards positive, leg roll outwards positive, ``w`` the swing's bump in
[0, 1]). The paper's outlook (Sec. X) asks for "more advanced feedback strategies";
this one is switchable (``TrialDefinition.step_feedback``) and its gains are
parameters (``k_step_p``, ``k_step_r``, 0 by default).
"""

from __future__ import annotations

from dataclasses import dataclass

from gaitopt.gait.clock import wrap_angle


def gyro_foot_correction(
    omega_roll_radps: float,
    omega_pitch_radps: float,
    k_r_s: float,
    k_p_s: float,
    leg_sign: int,
) -> tuple[float, float]:
    """(foot roll, foot pitch) corrections (rad) for one leg."""
    return leg_sign * k_r_s * omega_roll_radps, k_p_s * omega_pitch_radps


def step_adjustment(
    omega_roll_f_radps: float,
    omega_pitch_f_radps: float,
    k_step_p_s: float,
    k_step_r_s: float,
    leg_sign: int,
    swing_weight: float,
) -> tuple[float, float]:
    """(leg roll, leg pitch) added to one leg (rad): see the module docstring.

    Args:
        omega_roll_f_radps, omega_pitch_f_radps: filtered trunk rates (positive tipping
            left and backwards).
        k_step_p_s, k_step_r_s: the gains (s).
        leg_sign: Lambda, -1 left, +1 right.
        swing_weight: how much the leg is swinging, in [0, 1] (0 in stance).
    """
    return (
        -leg_sign * k_step_r_s * omega_roll_f_radps * swing_weight,
        -k_step_p_s * omega_pitch_f_radps * swing_weight,
    )


@dataclass
class RateFilter:
    """First-order low-pass of the two trunk rates (state: the filtered values)."""

    filter_s: float = 0.1
    roll_radps: float = 0.0
    pitch_radps: float = 0.0

    def update(self, roll_radps: float, pitch_radps: float, dt_s: float) -> None:
        alpha = dt_s / (self.filter_s + dt_s)
        self.roll_radps += alpha * (roll_radps - self.roll_radps)
        self.pitch_radps += alpha * (pitch_radps - self.pitch_radps)


@dataclass(frozen=True)
class ContactSettings:
    """How a heel strike is told from two noisy heel FSRs.

    A strike needs a *rising edge with hysteresis*: the summed heel force must have
    fallen below ``release_n`` (the foot was off the ground) and then exceed
    ``strike_n``. It must also be *plausible*: the leg's phase within
    ``window_rad`` of its nominal touchdown (phase 0). One strike per step: after a
    strike the detector re-arms only once the force falls below ``release_n``, and
    a heel that bounces within the same landing window does not strike twice.
    The numbers follow a feasibility study on a similar model where a plain
    threshold gave 2.8 strikes/s for 1.7 expected.
    """

    release_n: float = 0.5
    strike_n: float = 6.0
    window_rad: float = 0.8


@dataclass
class ContactDetector:
    """Heel-strike detection for one foot (state: armed or not)."""

    settings: ContactSettings
    armed: bool = False
    struck_in_window: bool = False

    def update(self, heel_force_n: float, leg_phase_rad: float) -> bool:
        """Feed one reading; True exactly at a detected heel strike."""
        s = self.settings
        in_window = abs(wrap_angle(leg_phase_rad)) < s.window_rad
        if not in_window:
            self.struck_in_window = False
        if heel_force_n < s.release_n:
            self.armed = True
            return False
        if self.armed and heel_force_n > s.strike_n:
            self.armed = False
            if in_window and not self.struck_in_window:
                self.struck_in_window = True
                return True
        return False
