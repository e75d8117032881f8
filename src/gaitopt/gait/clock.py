"""The central clock (Sec. IV) and the phase reset (Sec. V-B, Fig. 1).

The trunk phase ``phi_trunk`` in [-pi, pi) advances by ``2*pi*psi*dt``; ``psi`` is the
frequency of a full gait cycle (two steps). Leg ``Lambda`` (-1 left, +1 right) has
phase ``phi_trunk + Lambda*pi/2``. A phase reset at foot contact computes
``Delta = Phi_Reset_target - phi_trunk`` (wrapped) and adds it linearly over
``T_Trans``: ``phi_trunk = phi_old + (t - t_FC) * Delta / T_Trans``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TWO_PI = 2.0 * math.pi


def wrap_angle(phase_rad: float) -> float:
    """Map an angle to [-pi, pi)."""
    return (phase_rad + math.pi) % TWO_PI - math.pi


def leg_phase(phi_trunk_rad: float, leg_sign: int) -> float:
    """``phi_Leg = phi_Trunk + Lambda*pi/2`` wrapped to [-pi, pi)."""
    return wrap_angle(phi_trunk_rad + leg_sign * 0.5 * math.pi)


def reset_target_trunk_phase(phi_reset_rad: float, leg_sign: int) -> float:
    """Trunk phase that puts leg ``leg_sign``'s phase at ``Phi_Reset`` (its nominal touchdown).

    Left and right contacts are half a cycle apart: the targets differ by pi.
    """
    return wrap_angle(phi_reset_rad - leg_sign * 0.5 * math.pi)


@dataclass
class Clock:
    """The trunk phase and a phase reset in progress.

    Attributes:
        phase_rad: current trunk phase in [-pi, pi).
        fade_rate_radps: extra phase rate while a reset fades in (Delta / T_Trans).
        fade_left_s: time the fade still runs.
    """

    phase_rad: float = 0.0
    fade_rate_radps: float = 0.0
    fade_left_s: float = 0.0

    def advance(self, dt_s: float, psi_hz: float) -> None:
        """Move the clock on by ``dt_s`` at step frequency ``psi_hz``, fading any reset."""
        extra = 0.0
        if self.fade_left_s > 0.0:
            used = min(dt_s, self.fade_left_s)
            extra = self.fade_rate_radps * used
            self.fade_left_s -= used
        self.phase_rad = wrap_angle(self.phase_rad + TWO_PI * psi_hz * dt_s + extra)

    def reset(self, target_phase_rad: float, t_trans_s: float) -> float:
        """Start a reset towards ``target_phase_rad``; returns Delta_Reset (rad).

        A reset that arrives while an earlier one fades replaces it: Delta is computed
        from the phase as it is now, towards an absolute target.
        """
        delta = wrap_angle(target_phase_rad - self.phase_rad)
        if t_trans_s <= 0.0:
            self.phase_rad = wrap_angle(self.phase_rad + delta)
            self.fade_left_s = 0.0
            self.fade_rate_radps = 0.0
        else:
            self.fade_rate_radps = delta / t_trans_s
            self.fade_left_s = t_trans_s
        return delta
