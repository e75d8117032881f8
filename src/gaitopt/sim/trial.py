"""One walking trial (Sec. VI, VIII): a pure function of (parameters, definition, seed).

The robot of the definition starts standing, fades its gait in, and walks until its
trunk is ``d_exp`` away from where it started in the horizontal plane (any
direction, as the paper's simulation counts), until it falls (trunk tilted more
than ``fall_tilt_rad`` or the pelvis below ``fall_height_fraction`` of its standing
height), or until ``time_limit_s``. The walk is what happened; the definition's
objective plans it (a robust objective draws its robot and world from the seed) and
scores it: :func:`run_trial` does all three.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from operator import add
from typing import Any

import numpy as np

from gaitopt.definition.robot import RobotChoice
from gaitopt.definition.trial import TrialDefinition
from gaitopt.gait.engine import EngineConstants, FeedbackSwitches, GaitEngine, Sensors
from gaitopt.gait.scalar import at_least, clamp
from gaitopt.params import GaitParams
from gaitopt.sim import disturbances as dist
from gaitopt.sim.robot import SimRobot

__all__ = ["TrialDefinition", "TrialOutcome", "TrialTrace", "run_trial", "shared_robot"]


@dataclass(frozen=True)
class TrialOutcome:
    """What a trial gives.

    Attributes:
        distance_m: horizontal distance of the trunk from its start at the end.
        time_s: simulated duration (s).
        fell: the robot fell.
        reached: it got d_exp away without falling.
        reason: "reached", "fell", "timeout", "unstable" (the simulation blew up) or
            "invalid" (bad parameters; nothing was simulated).
        speed_mps: distance_m / time_s, the whole trial averaged, start-up included.
        top_speed_mps: the highest average speed over any ``top_speed_window_s``.
        fitness: the definition's objective's score of this walk (Sec. VI's f(d, v)).
        seed: the trial's seed.
        wall_s: wall-clock time the trial took (not part of the result proper).
        message: detail for "invalid" and "unstable".
    """

    distance_m: float
    time_s: float
    fell: bool
    reached: bool
    reason: str
    speed_mps: float
    top_speed_mps: float
    fitness: float
    seed: int
    wall_s: float = 0.0
    message: str = ""

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


_ROBOTS: dict[RobotChoice, SimRobot] = {}
_MAX_SHARED_ROBOTS = 8
"""Compiled robots kept per process (a robust objective walks a family of robots)."""


def shared_robot(choice: RobotChoice = RobotChoice()) -> SimRobot:
    """This process's robot of ``choice``: compiled once and reused by every trial.

    Raises:
        ValueError: the choice names no robot or a bad override.
    """
    robot = _ROBOTS.get(choice)
    if robot is None:
        if len(_ROBOTS) >= _MAX_SHARED_ROBOTS:
            _ROBOTS.pop(next(iter(_ROBOTS)))
        robot = _ROBOTS[choice] = SimRobot(choice.description())
    return robot


@dataclass
class TrialTrace:
    """Per-tick records of a trial, for figures and tests (only when asked for).

    Arrays have one row per control tick.
    """

    time_s: list[float] = field(default_factory=list)
    trunk_phase_rad: list[float] = field(default_factory=list)
    heel_force_n: list[tuple[float, float]] = field(default_factory=list)
    omega_radps: list[tuple[float, float]] = field(default_factory=list)
    torso_xyz_m: list[tuple[float, float, float]] = field(default_factory=list)
    contacts: list[tuple[float, int, float]] = field(default_factory=list)
    resets: list[tuple[float, int, float]] = field(default_factory=list)


def run_trial(
    params: GaitParams,
    settings: TrialDefinition = TrialDefinition(),
    seed: int = 0,
    *,
    trace: TrialTrace | None = None,
    robot: SimRobot | None = None,
    on_tick: Callable[[SimRobot, float], None] | None = None,
    engine_constants: EngineConstants = EngineConstants(),
) -> TrialOutcome:
    """Walk once and score the walk. Never raises for bad parameters or dynamics:
    see ``reason``.

    Args:
        params: all 13 gait parameters in physical units.
        settings: the trial's definition (robot, world, objective, limits).
        seed: seeds every random draw of the trial; same seed, same outcome, bit
            for bit.
        trace: if given, filled with per-tick records.
        robot: the simulated robot to use (default: this process's shared robot of
            the definition's choice; also where the objective draws another robot).
        on_tick: if given, called as ``on_tick(robot, t_s)`` after every control tick
            (after the physics steps and the sensor read, before the end checks), e.g.
            to render a video frame; it must not change the robot's state.
        engine_constants: the gait engine's fixed settings.
    """
    try:
        planned = settings.scorer.plan(settings, seed)
    except ValueError as err:
        return _failed(seed, "invalid", f"objective: {err}")
    (walk_definition, walk_seed), *more = planned
    if more:
        raise NotImplementedError("objectives of several walks per evaluation")
    if robot is not None and walk_definition.robot != settings.robot:
        robot = None  # the objective drew another robot: its own shared model walks
    walk = simulate_walk(
        params,
        walk_definition,
        walk_seed,
        trace=trace,
        robot=robot,
        on_tick=on_tick,
        engine_constants=engine_constants,
    )
    if walk.reason == "invalid":
        return walk
    return dataclasses.replace(walk, fitness=settings.score((walk,)))


def simulate_walk(
    params: GaitParams,
    settings: TrialDefinition = TrialDefinition(),
    seed: int = 0,
    *,
    trace: TrialTrace | None = None,
    robot: SimRobot | None = None,
    on_tick: Callable[[SimRobot, float], None] | None = None,
    engine_constants: EngineConstants = EngineConstants(),
) -> TrialOutcome:
    """What happens when the robot walks once: the outcome with ``fitness`` 0 (the
    objective scores it: :meth:`TrialDefinition.score`). Arguments as :func:`run_trial`."""
    wall_start = time.perf_counter()
    try:
        robot = robot or shared_robot(settings.robot)
        robot.set_steps_per_tick(settings.physics_steps_per_tick)
    except (TypeError, ValueError) as err:
        return _failed(seed, "invalid", str(err))
    try:
        params.validate(robot.parameters)
    except ValueError as err:
        return _failed(seed, "invalid", str(err))
    rng = np.random.default_rng(seed)
    world = settings.world
    n_servos = len(robot.actuator_names)
    draw = dist.sample(world, n_servos, settings.time_limit_s, rng)
    dt = robot.control_dt_s
    n_ticks = int(math.ceil(settings.time_limit_s / dt))
    noise = rng.standard_normal((n_ticks, 4))
    noise[:, :2] *= world.gyro_noise_radps
    noise[:, 2:] *= world.fsr_noise_n * math.sqrt(2.0)  # sum of two FSRs
    gyro_limit = robot.description.gyro_range_radps

    engine = GaitEngine(
        params,
        constants=engine_constants,
        feedback=FeedbackSwitches(
            gyro=settings.gyro_feedback,
            phase_reset=settings.phase_reset,
            step=settings.step_feedback,
        ),
    )
    dist.apply_to_model(robot, draw)
    try:
        first = engine.tick(Sensors(), 0.0)
        robot.reset(robot.servo_targets(first))
        # Everything the loop needs, looked up once, and plain Python floats in the
        # loop (no numpy calls where a list will do): a tick's physics is about
        # 100 us, and its Python must stay within a tenth of that (docs/BENCHMARKS.md).
        offsets = draw.offset_rad.tolist()
        pushes = dist.push_schedule(draw.pushes, dt, n_ticks)
        # one list per sensor (cheaper to build than a list per tick)
        roll_noise, pitch_noise, left_heel_noise, right_heel_noise = noise.T.tolist()
        torso_xpos = robot.torso_position()
        start_x, start_y = torso_xpos[:2].tolist()
        pelvis_xpos = robot.data.xpos[robot.pelvis_id]
        stand_height = float(pelvis_xpos[2])
        fall_height = settings.fall_height_fraction * stand_height
        fall_tilt = settings.fall_tilt_rad
        d_exp = settings.d_exp_m
        xfrc = robot.data.xfrc_applied[robot.torso_id]
        xs, ys = [start_x], [start_y]  # the trunk's path, for the top speed
        push = None
        reason = "timeout"
        distance = 0.0
        t = 0.0
        ticks = 0
        targets = first
        servo_targets = robot.servo_targets
        for tick in range(n_ticks):
            force = pushes.get(tick)
            if force is not push:  # xfrc_applied keeps its value between ticks
                xfrc[:3] = 0.0 if force is None else force
                push = force
            robot.step(list(map(add, servo_targets(targets), offsets)))  # calibration errors
            ticks = tick + 1
            t = ticks * dt
            if robot.is_unstable():
                reason = "unstable"
                break
            roll, pitch, f_left, f_right = robot.read()
            sensors = Sensors(
                clamp(roll + roll_noise[tick], -gyro_limit, gyro_limit),
                clamp(pitch + pitch_noise[tick], -gyro_limit, gyro_limit),
                at_least(f_left + left_heel_noise[tick], 0.0),
                at_least(f_right + right_heel_noise[tick], 0.0),
            )
            targets = engine.tick(sensors, dt)
            x, y, z = torso_xpos.tolist()
            xs.append(x)
            ys.append(y)
            distance = math.hypot(x - start_x, y - start_y)
            if trace is not None:
                trace.time_s.append(t)
                trace.trunk_phase_rad.append(engine.clock.phase_rad)
                trace.heel_force_n.append((sensors.heel_force_left_n, sensors.heel_force_right_n))
                trace.omega_radps.append((sensors.omega_roll_radps, sensors.omega_pitch_radps))
                trace.torso_xyz_m.append((x, y, z))
            if on_tick is not None:
                on_tick(robot, t)
            if distance >= d_exp:
                reason = "reached"
                break
            if robot.torso_tilt_rad() > fall_tilt or pelvis_xpos.item(2) < fall_height:
                reason = "fell"
                break
    finally:
        robot.data.xfrc_applied[:] = 0.0
        dist.reset_model(robot)
    if trace is not None:
        trace.contacts = list(engine.contacts)
        trace.resets = list(engine.resets)
    if reason == "unstable":
        message = f"the simulation became unstable at t = {t:.2f} s"
        return _failed(seed, "unstable", message, t, time.perf_counter() - wall_start)
    time_s = max(t, dt)
    reached = reason == "reached"
    window_ticks = max(1, int(round(settings.top_speed_window_s / dt)))
    return TrialOutcome(
        distance_m=distance,
        time_s=time_s,
        fell=reason == "fell",
        reached=reached,
        reason=reason,
        speed_mps=distance / time_s,
        top_speed_mps=top_speed(xs, ys, window_ticks, settings.top_speed_window_s),
        fitness=0.0,
        seed=seed,
        wall_s=time.perf_counter() - wall_start,
    )


def top_speed(xs: list[float], ys: list[float], window_ticks: int, window_s: float) -> float:
    """The highest average speed over ``window_ticks`` ticks of the path ``(xs, ys)``.

    ``max_k hypot(p_k - p_{k-w}) / window_s`` over ``k >= w`` (0 for a shorter
    path), bit for bit what a running maximum with ``math.hypot`` inside the loop
    gives: numpy finds the few ticks whose squared distance is within 1e-9 of the
    largest, and ``math.hypot`` decides between them. NaNs are ignored, as
    Python's ``max`` ignores them in a running maximum.
    """
    if len(xs) <= window_ticks:
        return 0.0
    x, y = np.asarray(xs), np.asarray(ys)
    dx = x[window_ticks:] - x[:-window_ticks]
    dy = y[window_ticks:] - y[:-window_ticks]
    sq = dx * dx + dy * dy
    finite = ~np.isnan(sq)
    if not finite.any():
        return 0.0
    peak = sq[finite].max()
    candidates = np.flatnonzero(finite & (sq >= peak * (1.0 - 1e-9)))
    moved = max(math.hypot(dx[i], dy[i]) for i in candidates)
    return max(0.0, moved / window_s)


def _failed(
    seed: int, reason: str, message: str, time_s: float = 0.0, wall_s: float = 0.0
) -> TrialOutcome:
    """A trial that produced no walk: "invalid" parameters or an "unstable" simulation.

    Fitness 0, like a fall at the start; an unstable simulation counts as a fall.
    """
    return TrialOutcome(
        distance_m=0.0,
        time_s=time_s,
        fell=reason == "unstable",
        reached=False,
        reason=reason,
        speed_mps=0.0,
        top_speed_mps=0.0,
        fitness=0.0,
        seed=seed,
        wall_s=wall_s,
        message=message,
    )
