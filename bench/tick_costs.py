"""What the parts of a control tick's Python cost right after MuJoCo's step, and hot.

    python bench/tick_costs.py [--sim-seconds 10] [--repeats 9] [--json]

Runs the default gait's trial once, recording its controls, pushes and sensor
readings, then replays the controls tick by tick (``gaitopt.bench.replay``'s
physics, bit for bit). After each tick's ``mj_step`` it times one part of the
trial's per-tick Python on that tick's state, twice in a row: the first call pays for
whatever the physics step has just evicted from the caches ("in place", as in a
trial), the second finds code and data where the first left them ("hot"). Parts:

- ``robot reads``: ``is_unstable``, ``read``, the trunk's position and tilt, the
  pelvis height (the trial's reads of ``MjData``);
- ``sensors``: the noisy, clamped :class:`~gaitopt.gait.engine.Sensors` of a reading;
- ``engine tick``: ``GaitEngine.tick`` fed the trial's own readings (two engines in
  lock step, so that the second call does the same work on the same state);
- ``nothing``: the timer alone.

Each part gets its own replay; the best of ``--repeats`` counts, in microseconds per
tick of wall clock (``time.perf_counter_ns`` around each call: a context switch
inflates a repeat, the best of several is the least disturbed).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable

import mujoco
import numpy as np

from gaitopt import bench
from gaitopt.gait.engine import FeedbackSwitches, GaitEngine, Sensors
from gaitopt.gait.scalar import at_least, clamp
from gaitopt.params import DEFAULTS
from gaitopt.sim import disturbances
from gaitopt.sim.trial import TrialDefinition, TrialTrace, run_trial, shared_robot

Part = Callable[[int], object]


def replay_timing(settings: TrialDefinition, records: list, part: Part) -> tuple[float, float]:
    """(in place, hot) microseconds per tick of ``part(tick)`` after each tick's step."""
    robot = shared_robot()
    m, d = robot.model, robot.data
    xfrc = d.xfrc_applied[robot.torso_id]
    draw = disturbances.sample(
        settings.world, m.nu, settings.time_limit_s, np.random.default_rng(0)
    )
    disturbances.apply_to_model(robot, draw)
    ns = time.perf_counter_ns
    first = second = 0
    try:
        robot.reset(GaitEngine(DEFAULTS, constants=settings.engine).tick(Sensors(), 0.0))
        for tick, (ctrl, push) in enumerate(records):
            d.ctrl[:] = ctrl
            xfrc[:] = push
            mujoco.mj_step(m, d, nstep=robot.steps_per_tick)
            start = ns()
            part(tick)
            middle = ns()
            part(tick)
            first += middle - start
            second += ns() - middle
    finally:
        d.xfrc_applied[:] = 0.0
        disturbances.reset_model(robot)
    return first / len(records) / 1e3, second / len(records) / 1e3


def parts(settings: TrialDefinition, trace: TrialTrace) -> dict[str, Callable[[], Part]]:
    """Each part as a factory (called once per replay) of ``part(tick)``."""
    robot = shared_robot()
    gyro_limit = robot.spec.gyro_range_radps
    pelvis_xpos = robot.data.xpos[robot.pelvis_id]
    torso_xpos = robot.torso_position()
    readings = [
        Sensors(roll, pitch, left, right)
        for (roll, pitch), (left, right) in zip(trace.omega_radps, trace.heel_force_n, strict=True)
    ]
    noise = np.random.default_rng(0).standard_normal((len(readings), 4)).T.tolist()
    dt = robot.control_dt_s

    def nothing() -> Part:
        return lambda tick: None

    def robot_reads() -> Part:
        def part(tick: int) -> object:
            robot.is_unstable()
            robot.read()
            x, y, _ = torso_xpos.tolist()
            return math.hypot(x, y), robot.torso_tilt_rad(), pelvis_xpos.item(2)

        return part

    def sensors() -> Part:
        roll_noise, pitch_noise, left_noise, right_noise = noise

        def part(tick: int) -> object:
            roll, pitch, left, right = readings[tick]
            return Sensors(
                clamp(roll + roll_noise[tick], -gyro_limit, gyro_limit),
                clamp(pitch + pitch_noise[tick], -gyro_limit, gyro_limit),
                at_least(left + left_noise[tick], 0.0),
                at_least(right + right_noise[tick], 0.0),
            )

        return part

    def engine_tick() -> Part:
        feedback = FeedbackSwitches(settings.gyro_feedback, settings.phase_reset)
        pair = [GaitEngine(DEFAULTS, settings.engine, feedback) for _ in range(2)]
        for engine in pair:
            engine.tick(Sensors(), 0.0)
        calls = [0]

        def part(tick: int) -> object:
            engine = pair[calls[0] % 2]  # the first call of a tick, then its twin
            calls[0] += 1
            return engine.tick(readings[tick], dt)

        return part

    return {
        "nothing": nothing,
        "robot reads": robot_reads,
        "sensors": sensors,
        "engine tick": engine_tick,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim-seconds", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.sim_seconds <= 0 or args.repeats < 1:
        parser.error("--sim-seconds must be positive and --repeats at least 1")
    settings = TrialDefinition(d_exp_m=1000.0, time_limit_s=args.sim_seconds)
    trace = TrialTrace()
    run_trial(DEFAULTS, settings, 0, trace=trace)
    records = bench.record_trial(settings, 0)
    factories = parts(settings, trace)
    best = {name: [math.inf, math.inf] for name in factories}
    for _ in range(args.repeats):
        for name, factory in factories.items():
            in_place, hot = replay_timing(settings, records, factory())
            best[name] = [min(best[name][0], in_place), min(best[name][1], hot)]
    result = {
        "sim_seconds": args.sim_seconds,
        "ticks": len(records),
        "us_per_tick": {
            name: {"in_place": round(b[0], 2), "hot": round(b[1], 2)} for name, b in best.items()
        },
        "load_average": [round(x, 2) for x in os.getloadavg()],
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"{'part':14s} {'in place':>9s} {'hot':>6s}   us per tick, {len(records)} ticks")
        for name, b in result["us_per_tick"].items():
            print(f"{name:14s} {b['in_place']:9.2f} {b['hot']:6.2f}")
        print(f"load average {result['load_average']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
