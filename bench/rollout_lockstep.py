"""Does lock-step batching with ``mujoco.rollout`` pay? The physics of B trials, tick by tick.

    python bench/rollout_lockstep.py [--batch 8] [--seconds 4] [--repeats 3]

Each of B trials (default gait, its own disturbed model per seed) is recorded once;
then the recorded controls are stepped three ways, one control tick (6 physics
steps) at a time as a closed loop must: (a) ``mj_step`` per trial per tick in this
thread; (b) one ``mujoco.rollout`` call per tick for the whole batch on 1 thread;
(c) the same on 2 threads. (b) and (c) copy the state in and out every tick and
cannot carry MuJoCo's solver warm start between ticks, so their physics is not
bit-identical to the trial's (it is close); this script only measures their speed.
Times are wall-clock (threads), best of ``--repeats``.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import time

import mujoco
import numpy as np
from mujoco import rollout

from gaitopt import bench, physics
from gaitopt.gait.engine import GaitEngine, Sensors
from gaitopt.params import DEFAULTS
from gaitopt.sim import disturbances
from gaitopt.sim.trial import TrialDefinition, shared_robot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=8)
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    robot = shared_robot()
    settings = TrialDefinition(d_exp_m=100.0, time_limit_s=args.seconds)
    models, states, controls = [], [], []
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    for seed in range(args.batch):
        records = bench.record_trial(settings, seed)
        draw = disturbances.sample(
            settings.world, robot.model.nu, args.seconds, np.random.default_rng(seed)
        )
        disturbances.apply_to_model(robot, draw)
        models.append(copy.copy(robot.model))
        robot.reset(GaitEngine(DEFAULTS).tick(Sensors(), 0.0))
        state = np.empty(mujoco.mj_stateSize(robot.model, spec))
        mujoco.mj_getState(robot.model, robot.data, state, spec)
        states.append(state)
        disturbances.reset_model(robot)
        controls.append(np.array([c for c, _ in records]))
    n_ticks = min(len(c) for c in controls)
    ctrl = np.stack([c[:n_ticks] for c in controls])  # (batch, ticks, nu)
    initial = np.stack(states)

    def plain() -> float:
        datas = [mujoco.MjData(m) for m in models]
        for m, d, s in zip(models, datas, initial, strict=True):
            mujoco.mj_setState(m, d, s, spec)
        start = time.perf_counter()
        for k in range(n_ticks):
            for b, (m, d) in enumerate(zip(models, datas, strict=True)):
                d.ctrl[:] = ctrl[b, k]
                mujoco.mj_step(m, d, nstep=physics.PHYSICS_STEPS_PER_TICK)
        return time.perf_counter() - start

    def lockstep(threads: int) -> float:
        datas = [mujoco.MjData(models[0]) for _ in range(threads)]
        state = initial.copy()
        start = time.perf_counter()
        with rollout.Rollout(nthread=threads) as r:
            for k in range(n_ticks):
                out, _ = r.rollout(
                    models,
                    datas,
                    state,
                    np.repeat(ctrl[:, k : k + 1], physics.PHYSICS_STEPS_PER_TICK, axis=1),
                )
                state = out[:, -1, :]
        return time.perf_counter() - start

    best = {"plain": np.inf, "rollout_1_thread": np.inf, "rollout_2_threads": np.inf}
    for _ in range(args.repeats):
        best["plain"] = min(best["plain"], plain())
        best["rollout_1_thread"] = min(best["rollout_1_thread"], lockstep(1))
        best["rollout_2_threads"] = min(best["rollout_2_threads"], lockstep(2))
    steps = args.batch * n_ticks * physics.PHYSICS_STEPS_PER_TICK
    result = {k + "_steps_per_s": round(steps / v) for k, v in best.items()}
    result |= {
        "speedup_1_thread": round(best["plain"] / best["rollout_1_thread"], 3),
        "speedup_2_threads": round(best["plain"] / best["rollout_2_threads"], 3),
        "batch": args.batch,
        "ticks": n_ticks,
        "load_average": [round(x, 2) for x in os.getloadavg()],
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
