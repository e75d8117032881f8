"""The trial loop before and after its optimisation, timed against each other.

    python bench/loop_before_after.py [--sim-seconds 10] [--repeats 7] [--json]

Times the plain reference loop (``tests/sim/reference_trial.py``, the loop as it
was) and ``run_trial`` alternately on the same seed and the same robot, ``--repeats``
times each, in CPU time of this process (``gaitopt.bench.cpu_clock``), and prints the
best time of each, the speed-up and the per-tick Python cost of each (trial time
minus a replay of the same controls and pushes through ``mj_step`` alone, and the
same loops with ``mj_step`` left out: the Python alone).
Run it from the repository root (it imports ``tests``).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from gaitopt import bench  # noqa: E402
from gaitopt.params import DEFAULTS  # noqa: E402
from gaitopt.sim.trial import TrialDefinition, run_trial, shared_robot  # noqa: E402
from tests.sim.reference_trial import reference_run_trial  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim-seconds", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    robot = shared_robot()
    settings = TrialDefinition(d_exp_m=1000.0, time_limit_s=args.sim_seconds)
    best = {"before": float("inf"), "after": float("inf"), "replay": float("inf")}
    ticks = 0
    for _ in range(args.repeats):
        for name, trial in (("before", reference_run_trial), ("after", run_trial)):
            start = bench.cpu_clock()
            outcome = trial(DEFAULTS, settings, 0)
            best[name] = min(best[name], bench.cpu_clock() - start)
            ticks = round(outcome.time_s / robot.control_dt_s)
        replay = bench.replay_wall_s(settings, seed=0)
        best["replay"] = min(best["replay"], replay)
    # the Python alone: the same loops with mj_step left out (the robot stays put)
    python_only = {"before": float("inf"), "after": float("inf")}
    robot.step = lambda targets: None  # type: ignore[method-assign]
    try:
        for _ in range(args.repeats):
            for name, trial in (("before", reference_run_trial), ("after", run_trial)):
                start = bench.cpu_clock()
                still = trial(DEFAULTS, settings, 0)
                python_only[name] = min(python_only[name], bench.cpu_clock() - start)
    finally:
        del robot.step
    still_ticks = round(still.time_s / robot.control_dt_s)
    result = {
        "sim_seconds": args.sim_seconds,
        "ticks": ticks,
        "before_cpu_s": round(best["before"], 4),
        "after_cpu_s": round(best["after"], 4),
        "speedup": round(best["before"] / best["after"], 3),
        "replay_cpu_s": round(best["replay"], 4),
        "before_python_us_per_tick": round((best["before"] - best["replay"]) / ticks * 1e6, 1),
        "after_python_us_per_tick": round((best["after"] - best["replay"]) / ticks * 1e6, 1),
        "before_python_only_us_per_tick": round(python_only["before"] / still_ticks * 1e6, 2),
        "after_python_only_us_per_tick": round(python_only["after"] / still_ticks * 1e6, 2),
        "before_replay_ratio": round(best["replay"] / best["before"], 3),
        "after_replay_ratio": round(best["replay"] / best["after"], 3),
        "load_average": [round(x, 2) for x in os.getloadavg()],
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for key, value in result.items():
            print(f"{key:32s} {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
