"""The trial loop as it was before issue 7's optimisation, kept as the reference.

``reference_run_trial`` is ``gaitopt.sim.trial.run_trial`` of commit 96536b5, with
the robot's ``read``, ``is_unstable`` and ``torso_tilt_rad`` of that commit inlined
(so that later edits of :mod:`gaitopt.sim.robot` cannot change it): a plain,
straightforward loop. ``tests/sim/test_fast_loop.py`` checks that the optimised
``run_trial`` gives bit-identical outcomes; ``bench/loop_before_after.py`` times the
two against each other. Do not optimise this file.
"""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np

from gaitopt.definition.trial import TrialDefinition
from gaitopt.fitness import fitness
from gaitopt.gait.engine import EngineConstants, FeedbackSwitches, GaitEngine, Sensors
from gaitopt.params import GaitParams
from gaitopt.sim import disturbances as dist
from gaitopt.sim.robot import SimRobot
from gaitopt.sim.trial import (
    TrialOutcome,
    TrialTrace,
    _failed,
    shared_robot,
)


def _read(robot: SimRobot) -> tuple[float, float, float, float]:
    sd = robot.data.sensordata
    g = sd[robot.sensors.gyro]
    fl = robot.sensors.fsr_left
    fr = robot.sensors.fsr_right
    return (-g[0], -g[1], sd[fl[0]] + sd[fl[1]], sd[fr[0]] + sd[fr[1]])


def _torso_tilt_rad(robot: SimRobot) -> float:
    up_z = robot.data.xmat[robot.torso_id][8]
    return math.acos(min(max(up_z, -1.0), 1.0))


def _is_unstable(robot: SimRobot) -> bool:
    d = robot.data
    if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
        return True
    v = d.qvel[robot.root_dof : robot.root_dof + 3]
    speed_sq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    return not speed_sq < SimRobot.MAX_PLAUSIBLE_SPEED_MPS**2


def reference_run_trial(
    params: GaitParams,
    settings: TrialDefinition = TrialDefinition(),
    seed: int = 0,
    *,
    trace: TrialTrace | None = None,
    robot: SimRobot | None = None,
) -> TrialOutcome:
    """The pre-issue-7 ``run_trial``, verbatim apart from the inlined robot methods."""
    wall_start = time.perf_counter()
    try:
        params.validate()
    except ValueError as err:
        return _failed(seed, "invalid", str(err))
    robot = robot or shared_robot()
    rng = np.random.default_rng(seed)
    n_servos = len(robot.actuator_names)
    draw = dist.sample(settings.world, n_servos, settings.time_limit_s, rng)
    dt = robot.control_dt_s
    n_ticks = int(math.ceil(settings.time_limit_s / dt))
    noise = rng.standard_normal((n_ticks, 4))
    noise[:, :2] *= settings.world.gyro_noise_radps
    noise[:, 2:] *= settings.world.fsr_noise_n * math.sqrt(2.0)  # sum of two FSRs
    gyro_limit = robot.description.gyro_range_radps

    engine = GaitEngine(
        params,
        constants=EngineConstants(),
        feedback=FeedbackSwitches(gyro=settings.gyro_feedback, phase_reset=settings.phase_reset),
    )
    dist.apply_to_model(robot, draw)
    try:
        first = engine.tick(Sensors(), 0.0)
        offsets = draw.offset_rad
        robot.reset(first)
        start_xy = robot.torso_position()[:2].copy()
        stand_height = float(robot.data.xpos[robot.pelvis_id][2])
        xfrc = robot.data.xfrc_applied[robot.torso_id]
        window_ticks = max(1, int(round(settings.top_speed_window_s / dt)))
        history = np.empty((n_ticks + 1, 2))
        history[0] = start_xy
        top_speed = 0.0
        reason = "timeout"
        distance = 0.0
        t = 0.0
        ticks = 0
        targets = first
        for tick in range(n_ticks):
            push = dist.push_force(draw.pushes, t)
            if push is None:
                xfrc[:3] = 0.0
            else:
                xfrc[:3] = push
            robot.step(np.add(targets, offsets))
            ticks = tick + 1
            t = ticks * dt
            if _is_unstable(robot):
                reason = "unstable"
                break
            roll, pitch, f_left, f_right = _read(robot)
            n = noise[tick]
            sensors = Sensors(
                min(max(roll + n[0], -gyro_limit), gyro_limit),
                min(max(pitch + n[1], -gyro_limit), gyro_limit),
                max(f_left + n[2], 0.0),
                max(f_right + n[3], 0.0),
            )
            targets = engine.tick(sensors, dt)
            xy = robot.torso_position()[:2]
            history[ticks] = xy
            distance = math.hypot(xy[0] - start_xy[0], xy[1] - start_xy[1])
            if ticks >= window_ticks:
                back = history[ticks - window_ticks]
                moved = math.hypot(xy[0] - back[0], xy[1] - back[1])
                top_speed = max(top_speed, moved / settings.top_speed_window_s)
            if trace is not None:
                trace.time_s.append(t)
                trace.trunk_phase_rad.append(engine.clock.phase_rad)
                trace.heel_force_n.append((sensors.heel_force_left_n, sensors.heel_force_right_n))
                trace.omega_radps.append((sensors.omega_roll_radps, sensors.omega_pitch_radps))
                trace.torso_xyz_m.append(tuple(robot.torso_position()))
            if distance >= settings.d_exp_m:
                reason = "reached"
                break
            if (
                _torso_tilt_rad(robot) > settings.fall_tilt_rad
                or robot.data.xpos[robot.pelvis_id][2]
                < settings.fall_height_fraction * stand_height
            ):
                reason = "fell"
                break
    finally:
        robot.data.xfrc_applied[:] = 0.0
        dist.reset_model(robot)
    if trace is not None:
        trace.contacts = list(engine.contacts)
        trace.resets = list(engine.resets)
    if reason == "unstable":
        return TrialOutcome(
            distance_m=0.0,
            time_s=t,
            fell=True,
            reached=False,
            reason="unstable",
            speed_mps=0.0,
            top_speed_mps=0.0,
            fitness=0.0,
            seed=seed,
            wall_s=time.perf_counter() - wall_start,
            message=f"the simulation became unstable at t = {t:.2f} s",
        )
    time_s = max(t, dt)
    reached = reason == "reached"
    return TrialOutcome(
        distance_m=distance,
        time_s=time_s,
        fell=reason == "fell",
        reached=reached,
        reason=reason,
        speed_mps=distance / time_s,
        top_speed_mps=top_speed,
        fitness=fitness(distance, time_s, settings.d_exp_m, settings.v_max_mps),
        seed=seed,
        wall_s=time.perf_counter() - wall_start,
    )
