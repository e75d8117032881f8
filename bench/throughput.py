"""Throughput of one simulated trial against MuJoCo's raw stepping on the same model.

    python bench/throughput.py [--sim-seconds 10] [--repeats 3]
    python bench/throughput.py --steps   # constraint rows and solver iterations per step

A thin wrapper of :func:`gaitopt.bench.throughput` (``gaitopt bench`` prints the same
figures and more). Prints, measured in this one run on this machine, in CPU time of
this process:
- physics_steps_per_s: mj_step on the Jupp model, constant targets (the robot stands);
- trial_steps_per_s: physics steps per second inside run_trial (gait engine, feedback,
  disturbances and bookkeeping included);
- ratio: trial / physics;
- replay_steps_per_s: mj_step alone replaying the trial's own controls and pushes,
  tick by tick (the same walking physics, bit for bit, with no Python gait in the
  loop), and replay_ratio = trial / replay: the share of the trial's cost that is
  MuJoCo's own;
- realtime factors: simulated seconds per CPU second for both.
The best of ``--repeats`` runs counts for each (the least disturbed by other load).
"""

from __future__ import annotations

import argparse
import json
import os

import mujoco

from gaitopt import bench
from gaitopt.sim.trial import shared_robot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim-seconds", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--steps",
        action="store_true",
        help="instead: per physics step, what the solver works on, standing and walking",
    )
    args = parser.parse_args()
    if args.steps:
        stats = {
            "standing": bench.step_stats(args.sim_seconds, walking=False),
            "walking": bench.step_stats(args.sim_seconds),
        }
        print(json.dumps(stats, indent=2))
        return
    result = bench.throughput(args.sim_seconds, args.repeats)
    result["timestep_s"] = shared_robot().model.opt.timestep
    result["mujoco"] = mujoco.__version__
    result["load_average"] = [round(x, 2) for x in os.getloadavg()]
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
