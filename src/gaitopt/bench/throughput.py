"""Physics, trial and replay rates on one core, interleaved, in CPU time.

- ``physics_steps_per_s``: ``mj_step`` on the standing robot with constant targets;
- ``trial_steps_per_s``: physics steps per second inside ``run_trial`` (gait engine,
  feedback, noise, pushes, bookkeeping), and ``ratio`` = trial / physics;
- ``replay_steps_per_s``: ``mj_step`` alone replaying the trial's own controls and
  pushes tick by tick (the same walking physics, bit for bit, with no Python in the
  loop), and ``replay_ratio`` = trial / replay: what the trial loop adds to the
  physics (target >= 0.9);
- what a trial costs: ``trial_cpu_s_per_sim_s`` (CPU seconds per simulated second of
  walking) and ``default_trial_cpu_s`` (one 4.5 m trial of the hand-tuned gait,
  seed 0, start to finish), at the model's timestep ``timestep_s``.

Walking physics costs more per step than standing physics (the solver's contacts,
backlash stops and dry friction change every step), so ``ratio`` = trial / standing
physics says how much walking costs, not how good the loop is: the replay is the
yardstick of the loop.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from gaitopt.cputime import cpu_clock
from gaitopt.definition.trial import TrialDefinition
from gaitopt.sim.trial import run_trial, shared_robot


def physics_steps_per_s(sim_seconds: float) -> float:
    """``mj_step`` on the standing robot, targets held constant (no Python in the loop)."""
    import mujoco

    from gaitopt.gait.engine import EngineConstants, GaitEngine, Sensors
    from gaitopt.params import DEFAULTS

    robot = shared_robot()
    standing = GaitEngine(DEFAULTS, EngineConstants()).tick(Sensors(), 0.0)
    robot.reset(standing)
    m, d = robot.model, robot.data
    n_ticks = int(sim_seconds / robot.control_dt_s)
    start = cpu_clock()
    for _ in range(n_ticks):
        mujoco.mj_step(m, d, nstep=robot.steps_per_tick)
    return n_ticks * robot.steps_per_tick / (cpu_clock() - start)


def _long_trial(sim_seconds: float) -> TrialDefinition:
    # a far away goal: the trial runs for exactly sim_seconds unless the robot falls
    return TrialDefinition(d_exp_m=1000.0, time_limit_s=sim_seconds)


def trial_steps_per_s(sim_seconds: float, seed: int = 0) -> tuple[float, str]:
    """Physics steps per wall-clock second inside one ``run_trial`` of the default gait."""
    from gaitopt.params import DEFAULTS

    robot = shared_robot()
    start = cpu_clock()
    outcome = run_trial(DEFAULTS, _long_trial(sim_seconds), seed)
    wall = cpu_clock() - start
    return outcome.time_s / robot.model.opt.timestep / wall, outcome.reason


def record_trial(settings: TrialDefinition, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """Run one trial of the default gait, recording (ctrl, trunk push) before each tick."""
    from gaitopt.params import DEFAULTS

    robot = shared_robot()
    xfrc = robot.data.xfrc_applied[robot.torso_id]
    records: list[tuple[np.ndarray, np.ndarray]] = []
    original = robot.step

    def recording_step(targets: Any) -> None:
        records.append((np.array(targets, dtype=float), xfrc.copy()))
        original(targets)

    robot.step = recording_step  # type: ignore[method-assign]
    try:
        run_trial(DEFAULTS, settings, seed)
    finally:
        del robot.step
    return records


def step_stats(
    sim_seconds: float = 10.0, seed: int = 0, *, walking: bool = True
) -> dict[str, float]:
    """Per physics step, means of what the constraint solver works on and how long.

    ``walking``: a trial of the default gait, its ticks stepped one physics step at
    a time (the same physics: ``mj_step`` with ``nstep=6`` is six single steps);
    otherwise the standing robot with constant targets, as
    :func:`physics_steps_per_s`. Keys: ``iterations`` (``solver_niter``),
    ``constraint_rows`` (``nefc``), ``contacts`` (``ncon``), ``limit_rows`` (joint
    limits: the backlash stops) and ``friction_rows`` (the servos' dry friction).
    """
    import mujoco

    from gaitopt.gait.engine import EngineConstants, GaitEngine, Sensors
    from gaitopt.params import DEFAULTS

    robot = shared_robot()
    m, d = robot.model, robot.data
    limit = int(mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT)
    friction = int(mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF)
    rows: list[tuple[int, int, int, int, int]] = []

    def counting_step(targets: Any) -> None:
        d.ctrl[:] = targets
        for _ in range(robot.steps_per_tick):
            mujoco.mj_step(m, d)
            types = d.efc_type[: d.nefc]
            rows.append(
                (
                    int(d.solver_niter[0]),
                    d.nefc,
                    d.ncon,
                    int(np.count_nonzero(types == limit)),
                    int(np.count_nonzero(types == friction)),
                )
            )

    if walking:
        robot.step = counting_step  # type: ignore[method-assign]
        try:
            run_trial(DEFAULTS, _long_trial(sim_seconds), seed)
        finally:
            del robot.step
    else:
        standing = GaitEngine(DEFAULTS, EngineConstants()).tick(Sensors(), 0.0)
        robot.reset(standing)
        for _ in range(int(sim_seconds / robot.control_dt_s)):
            counting_step(standing)
    means = np.mean(np.asarray(rows, dtype=float), axis=0)
    keys = ("iterations", "constraint_rows", "contacts", "limit_rows", "friction_rows")
    return {k: round(float(v), 2) for k, v in zip(keys, means, strict=True)}


def solver_iterations_per_step(sim_seconds: float = 10.0, seed: int = 0) -> float:
    """Mean constraint-solver iterations per physics step in a trial of the default gait."""
    return step_stats(sim_seconds, seed)["iterations"]


def replay(
    records: Sequence[tuple[np.ndarray, np.ndarray]], settings: TrialDefinition, seed: int = 0
) -> tuple[float, np.ndarray]:
    """``mj_step`` alone through recorded ticks: (wall time, final qpos).

    Starts as the trial did (same disturbed model, same standing pose), so it is
    the same physics bit for bit, without the gait in the loop.
    """
    import mujoco

    from gaitopt.gait.engine import EngineConstants, FeedbackSwitches, GaitEngine, Sensors
    from gaitopt.params import DEFAULTS
    from gaitopt.sim import disturbances

    robot = shared_robot()
    xfrc = robot.data.xfrc_applied[robot.torso_id]
    draw = disturbances.sample(
        settings.world, robot.model.nu, settings.time_limit_s, np.random.default_rng(seed)
    )
    engine = GaitEngine(
        DEFAULTS,
        constants=EngineConstants(),
        feedback=FeedbackSwitches(settings.gyro_feedback, settings.phase_reset),
    )
    disturbances.apply_to_model(robot, draw)
    try:
        robot.reset(engine.tick(Sensors(), 0.0))
        m, d = robot.model, robot.data
        start = cpu_clock()
        for ctrl, push in records:
            d.ctrl[:] = ctrl
            xfrc[:] = push
            mujoco.mj_step(m, d, nstep=robot.steps_per_tick)
        wall = cpu_clock() - start
        qpos = d.qpos.copy()
    finally:
        robot.data.xfrc_applied[:] = 0.0
        disturbances.reset_model(robot)
    return wall, qpos


def replay_wall_s(settings: TrialDefinition, seed: int = 0) -> float:
    """Wall time of ``mj_step`` alone replaying the default gait's trial (see :func:`replay`)."""
    return replay(record_trial(settings, seed), settings, seed)[0]


def default_trial_cpu_s(settings: TrialDefinition = TrialDefinition(), seed: int = 0) -> float:
    """CPU seconds of one whole trial of the hand-tuned gait (4.5 m by default)."""
    from gaitopt.params import DEFAULTS

    start = cpu_clock()
    run_trial(DEFAULTS, settings, seed)
    return cpu_clock() - start


def throughput(sim_seconds: float = 10.0, repeats: int = 3) -> dict[str, Any]:
    """Physics, trial and replay rates and a default trial's cost, interleaved, best of
    ``repeats``."""
    robot = shared_robot()  # compile once, outside the timing
    run_trial_settings = TrialDefinition()
    robot.set_steps_per_tick(run_trial_settings.physics_steps_per_tick)
    dt = robot.model.opt.timestep
    raw = trial = replay = 0.0
    one_trial = float("inf")
    reason = ""
    settings = _long_trial(sim_seconds)
    for _ in range(repeats):
        one_trial = min(one_trial, default_trial_cpu_s(run_trial_settings))
        raw = max(raw, physics_steps_per_s(sim_seconds))
        rate, reason = trial_steps_per_s(sim_seconds)
        trial = max(trial, rate)
        steps = round(sim_seconds / dt) if reason == "timeout" else None
        wall = replay_wall_s(settings)
        if steps is not None:
            replay = max(replay, steps / wall)
    return {
        "timestep_s": dt,
        "trial_cpu_s_per_sim_s": round(1.0 / (trial * dt), 5),
        "default_trial_cpu_s": round(one_trial, 3),
        "physics_steps_per_s": round(raw),
        "trial_steps_per_s": round(trial),
        "ratio": round(trial / raw, 3),
        "replay_steps_per_s": round(replay) if replay else None,
        "replay_ratio": round(trial / replay, 3) if replay else None,
        "physics_realtime_factor": round(raw * dt, 1),
        "trial_realtime_factor": round(trial * dt, 1),
        "trial_end": reason,
    }
