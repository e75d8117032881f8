"""Sec. V's feedback, checked in the simulation: does each do what it claims?"""

import math

import numpy as np
import pytest

from gaitopt.definition import world
from gaitopt.gait.clock import wrap_angle
from gaitopt.gait.engine import EngineConstants, FeedbackSwitches, GaitEngine, Sensors
from gaitopt.params import DEFAULTS
from gaitopt.sim.trial import TrialDefinition, TrialTrace, run_trial, shared_robot

STANDING = EngineConstants(shift_fade_start_s=1e9)  # never starts walking


def rms_trunk_rates_after_push(k_r: float, k_p: float, force_n: tuple[float, float, float]):
    """Stand, push the trunk for 0.1 s at t = 1 s, return RMS (roll, pitch) rate over 1.5 s."""
    robot = shared_robot()
    params = DEFAULTS.replace(k_r=k_r, k_p=k_p)
    engine = GaitEngine(params, STANDING, FeedbackSwitches(gyro=True, phase_reset=False))
    targets = engine.tick(Sensors(), 0.0)
    robot.reset(targets)
    dt = robot.control_dt_s
    rates = []
    try:
        for k in range(int(2.5 / dt)):
            t = k * dt
            robot.data.xfrc_applied[robot.torso_id, :3] = force_n if 1.0 <= t < 1.1 else 0.0
            robot.step(targets)
            sensors = robot.sensors_now()
            targets = engine.tick(sensors, dt)
            if t >= 1.0:
                rates.append((sensors.omega_roll_radps, sensors.omega_pitch_radps))
            assert robot.torso_tilt_rad() < 1.0, "the standing robot fell"
    finally:
        robot.data.xfrc_applied[:] = 0.0
    return np.sqrt(np.mean(np.square(rates), axis=0))


def test_roll_gyro_feedback_opposes_a_sideways_push():
    off = rms_trunk_rates_after_push(0.0, 0.0, (0.0, 5.0, 0.0))
    on = rms_trunk_rates_after_push(DEFAULTS.k_r, 0.0, (0.0, 5.0, 0.0))
    assert on[0] < 0.85 * off[0]


def test_pitch_gyro_feedback_opposes_a_forward_push():
    off = rms_trunk_rates_after_push(0.0, 0.0, (3.0, 0.0, 0.0))
    on = rms_trunk_rates_after_push(0.0, DEFAULTS.k_p, (3.0, 0.0, 0.0))
    assert on[1] < 0.8 * off[1]


def contact_phase_error(phase_reset: bool, phi_reset: float) -> tuple[float, int, int]:
    """Mean |leg phase at heel strike - Phi_Reset| in steady walking, strikes, resets."""
    settings = TrialDefinition(
        d_exp_m=100.0,
        time_limit_s=8.0,
        phase_reset=phase_reset,
        world=world.NONE,
    )
    trace = TrialTrace()
    outcome = run_trial(DEFAULTS.replace(phi_reset=phi_reset), settings, 0, trace=trace)
    assert not outcome.fell
    steady = [phi for t, _sign, phi in trace.contacts if t > 3.0]
    error = float(np.mean([abs(wrap_angle(phi - phi_reset)) for phi in steady]))
    return error, len(trace.contacts), len(trace.resets)


@pytest.mark.parametrize("phi_reset", [-0.8, 0.3])
def test_phase_reset_pulls_the_phase_at_contact_towards_phi_reset(phi_reset):
    error_off, strikes_off, resets_off = contact_phase_error(False, phi_reset)
    error_on, strikes_on, resets_on = contact_phase_error(True, phi_reset)
    assert resets_off == 0
    # one reset per detected strike, about two strikes per cycle at psi = 1.6 Hz
    assert resets_on == strikes_on
    assert strikes_on > 2 * 1.6 * 4
    # without the reset the heel strikes at about -0.4 rad, wherever Phi_Reset is
    assert error_on < 0.85 * error_off


def test_phase_reset_changes_the_trunk_phase_by_delta():
    settings = TrialDefinition(d_exp_m=100.0, time_limit_s=5.0, world=world.NONE)
    trace = TrialTrace()
    run_trial(DEFAULTS, settings, 0, trace=trace)
    assert trace.resets
    dt = trace.time_s[1] - trace.time_s[0]
    t_reset, _sign, delta = trace.resets[-3]
    i = int(round(t_reset / dt))  # the tick of the strike
    n_fade = int(math.ceil(DEFAULTS.t_trans / dt))
    # free-running phase would advance 2*pi*psi per second; the reset adds delta on top
    advance = wrap_angle(trace.trunk_phase_rad[i + n_fade] - trace.trunk_phase_rad[i - 1])
    free = 2 * math.pi * DEFAULTS.psi * dt * (n_fade + 1)
    assert wrap_angle(advance - free) == pytest.approx(delta, abs=1e-6)
