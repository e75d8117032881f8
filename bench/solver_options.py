"""MuJoCo solver settings against the shipped ones: iterations, ratio and what the walk does.

    python bench/solver_options.py [--sim-seconds 5] [--repeats 4] [--walk-seeds 4]

For each setting (changed at run time on this process's robot, nothing shipped
changes), measured in one run, interleaved, CPU time, best of ``--repeats``:
the standing robot's physics rate, the closed-loop trial's rate, their ratio, the
mean Newton (or CG, PGS) iterations per physics step of a 10 s trial of the
default gait, and the time the default gait takes to 4.5 m on seeds
0..``--walk-seeds``-1 (``fell`` where it falls): a setting that changes those
changes the simulated robot. Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
from typing import Any

import mujoco

from gaitopt import bench
from gaitopt.params import DEFAULTS
from gaitopt.sim.trial import TrialDefinition, run_trial, shared_robot

SETTINGS: dict[str, dict[str, Any]] = {
    "as shipped": {},
    "tolerance 1e-6": {"tolerance": 1e-6},
    "tolerance 1e-5": {"tolerance": 1e-5},
    "tolerance 1e-4": {"tolerance": 1e-4},
    "tolerance 1e-3": {"tolerance": 1e-3},
    "dense Jacobian": {"jacobian": int(mujoco.mjtJacobian.mjJAC_DENSE)},
    "sparse Jacobian": {"jacobian": int(mujoco.mjtJacobian.mjJAC_SPARSE)},
    "sparse Jacobian, tolerance 1e-5": {
        "jacobian": int(mujoco.mjtJacobian.mjJAC_SPARSE),
        "tolerance": 1e-5,
    },
    "at most 10 line-search iterations": {"ls_iterations": 10},
    "CG solver": {"solver": int(mujoco.mjtSolver.mjSOL_CG)},
    "PGS solver": {"solver": int(mujoco.mjtSolver.mjSOL_PGS)},
    "at most 2 iterations": {"iterations": 2},
    "elliptic cone": {"cone": int(mujoco.mjtCone.mjCONE_ELLIPTIC)},
    "Euler integrator": {"integrator": int(mujoco.mjtIntegrator.mjINT_EULER)},
}
_FIELDS = ("tolerance", "jacobian", "solver", "iterations", "ls_iterations", "cone", "integrator")
_SHIPPED: dict[str, Any] = {}


def use(name: str) -> None:
    """This process's robot with the solver setting ``name`` of :data:`SETTINGS`."""
    opt = shared_robot().model.opt
    if not _SHIPPED:
        _SHIPPED.update({f: getattr(opt, f) for f in _FIELDS})
    for field, value in {**_SHIPPED, **SETTINGS[name]}.items():
        setattr(opt, field, value)


def walk(seeds: int) -> list[str]:
    """Time to 4.5 m of the default gait per seed, or how the trial ended."""
    out = []
    for seed in range(seeds):
        o = run_trial(DEFAULTS, TrialDefinition(), seed)
        out.append(f"{o.time_s:.1f} s" if o.reached else o.reason)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim-seconds", type=float, default=5.0)
    parser.add_argument("--repeats", type=int, default=4)
    parser.add_argument("--walk-seeds", type=int, default=4)
    args = parser.parse_args()
    result: dict[str, Any] = {"load_average_start": [round(x, 2) for x in os.getloadavg()]}
    rates = {name: [0.0, 0.0] for name in SETTINGS}
    bench.trial_steps_per_s(1.0)  # untimed: first-call costs stay out
    for _ in range(args.repeats):
        for name in SETTINGS:
            use(name)
            r = rates[name]
            r[0] = max(r[0], bench.physics_steps_per_s(args.sim_seconds))
            r[1] = max(r[1], bench.trial_steps_per_s(args.sim_seconds)[0])
    rows = {}
    for name, (physics, trial) in rates.items():
        use(name)
        rows[name] = {
            "physics_steps_per_s": round(physics),
            "trial_steps_per_s": round(trial),
            "ratio": round(trial / physics, 3),
            "iterations_per_step": round(bench.solver_iterations_per_step(), 2),
            "walk_to_4_5_m": walk(args.walk_seeds),
        }
    use("as shipped")
    result["settings"] = rows
    result["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    result["mujoco"] = mujoco.__version__
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
