"""Throughput of one simulated trial against MuJoCo's raw stepping on the same model.

    python bench/throughput.py [--sim-seconds 20] [--repeats 3]

Prints, measured in this one run on this machine:
- physics_steps_per_s: mj_step on the Jupp model, constant targets (the robot stands);
- trial_steps_per_s: physics steps per second inside run_trial (gait engine, feedback,
  disturbances and bookkeeping included);
- ratio: trial / physics;
- replay_steps_per_s: mj_step alone replaying the trial's own joint targets, tick by
  tick (the physics of the same walking motion, contacts and all, with no Python gait
  in the loop), and replay_ratio = trial / replay: the share of the trial's cost that
  is MuJoCo's own;
- realtime factors: simulated seconds per wall-clock second for both.
The best of ``--repeats`` runs counts for each (the least disturbed by other load).
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np

from gaitopt.gait.engine import EngineConstants, GaitEngine, Sensors
from gaitopt.params import DEFAULTS
from gaitopt.sim import disturbances, jupp
from gaitopt.sim.trial import TrialSettings, run_trial, shared_robot


def raw_steps_per_s(sim_seconds: float) -> float:
    robot = shared_robot()
    standing = GaitEngine(DEFAULTS, EngineConstants()).tick(Sensors(), 0.0)
    robot.reset(standing)
    robot.data.ctrl[:] = standing
    n_ticks = int(sim_seconds / robot.control_dt_s)
    start = time.perf_counter()
    for _ in range(n_ticks):
        mujoco.mj_step(robot.model, robot.data, nstep=jupp.PHYSICS_SUBSTEPS)
    return n_ticks * jupp.PHYSICS_SUBSTEPS / (time.perf_counter() - start)


def trial_steps_per_s(sim_seconds: float) -> tuple[float, str]:
    robot = shared_robot()
    # far away goal: the trial runs for exactly sim_seconds unless the robot falls
    settings = TrialSettings(d_exp_m=1000.0, time_limit_s=sim_seconds)
    start = time.perf_counter()
    outcome = run_trial(DEFAULTS, settings, seed=0)
    wall = time.perf_counter() - start
    steps = outcome.time_s / robot.model.opt.timestep
    return steps / wall, outcome.reason


def replay_steps_per_s(sim_seconds: float) -> float:
    """Record the trial's targets per tick, then time mj_step alone replaying them."""
    robot = shared_robot()
    settings = TrialSettings(d_exp_m=1000.0, time_limit_s=sim_seconds)
    recorded: list = []
    original = robot.step

    def recording_step(targets):
        recorded.append(np.array(targets, dtype=float))
        original(targets)

    robot.step = recording_step
    try:
        run_trial(DEFAULTS, settings, seed=0)
    finally:
        del robot.step
    # the same start as the trial: same disturbance draw, same initial pose
    draw = disturbances.sample(
        settings.disturbances, robot.model.nu, sim_seconds, np.random.default_rng(0)
    )
    disturbances.apply_to_model(robot, draw)
    robot.reset(recorded[0])
    m, d = robot.model, robot.data
    start = time.perf_counter()
    for targets in recorded:
        d.ctrl[:] = targets
        mujoco.mj_step(m, d, nstep=jupp.PHYSICS_SUBSTEPS)
    wall = time.perf_counter() - start
    disturbances.reset_model(robot)
    return len(recorded) * jupp.PHYSICS_SUBSTEPS / wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim-seconds", type=float, default=20.0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    shared_robot()  # compile once, outside the timing
    raw, trial, replay = 0.0, 0.0, 0.0
    reason = ""
    for _ in range(args.repeats):
        raw = max(raw, raw_steps_per_s(args.sim_seconds))
        t, reason = trial_steps_per_s(args.sim_seconds)
        trial = max(trial, t)
        replay = max(replay, replay_steps_per_s(args.sim_seconds))
    dt = shared_robot().model.opt.timestep
    result = {
        "physics_steps_per_s": round(raw),
        "trial_steps_per_s": round(trial),
        "ratio": round(trial / raw, 3),
        "replay_steps_per_s": round(replay),
        "replay_ratio": round(trial / replay, 3),
        "physics_realtime_factor": round(raw * dt, 1),
        "trial_realtime_factor": round(trial * dt, 1),
        "trial_end": reason,
        "timestep_s": dt,
        "mujoco": mujoco.__version__,
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
