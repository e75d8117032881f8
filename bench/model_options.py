"""Two model options against the model as shipped: constraint islands and dry friction.

    python bench/model_options.py [--sim-seconds 5] [--repeats 6] [--seeds 50] [--workers 2]

- "islands on": MuJoCo's constraint islands, which the shipped model switches off
  (the robot is one island; trials are bit-identical either way, a test checks it):
  the model before the loop's optimisation, for the before/after figure.
- "no dry friction": every servo joint's ``frictionloss`` set to 0 (gearbox dry
  friction, 0.02 N m legs and trunk, 0.01 N m arms: docs/robot.md). Each is one
  more constraint row the solver has to settle every step, and walking makes those
  rows switch between stick and slip. Tried, not kept: it changes the robot.

Measured in one run:
- in this process, CPU time, interleaved, best of ``--repeats``: the standing
  robot's physics rate, the closed-loop trial's rate, their ratio, and the mean
  Newton iterations per physics step of a trial, for each model;
- the feedback ablation (``gaitopt ablation``, the same seeds) with and without dry
  friction, in worker processes whose robot gets the same change.

It prints one JSON object. Nothing here changes the shipped model.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import mujoco

from gaitopt import bench
from gaitopt.params import DEFAULTS
from gaitopt.sim.ablation import run_ablation
from gaitopt.sim.trial import shared_robot

ISLAND = int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
_SHIPPED: dict[str, Any] = {}


def set_model(name: str) -> None:
    """This process's robot as shipped, or with one option of :data:`MODELS` changed."""
    m = shared_robot().model
    if not _SHIPPED:
        _SHIPPED.update(frictionloss=m.dof_frictionloss.copy(), disableflags=m.opt.disableflags)
    m.dof_frictionloss[:] = 0.0 if name == "no dry friction" else _SHIPPED["frictionloss"]
    flags = _SHIPPED["disableflags"]
    m.opt.disableflags = flags & ~ISLAND if name == "islands on" else flags


def _without_dry_friction() -> None:
    set_model("no dry friction")


def rates(sim_seconds: float, repeats: int) -> dict[str, dict[str, float]]:
    out = {name: {"physics_steps_per_s": 0.0, "trial_steps_per_s": 0.0} for name in MODELS}
    bench.trial_steps_per_s(1.0)  # untimed: first-call costs (imports, caches) stay out
    for _ in range(repeats):
        for name in MODELS:
            set_model(name)
            r = out[name]
            r["physics_steps_per_s"] = max(
                r["physics_steps_per_s"], bench.physics_steps_per_s(sim_seconds)
            )
            r["trial_steps_per_s"] = max(
                r["trial_steps_per_s"], bench.trial_steps_per_s(sim_seconds)[0]
            )
    for name in MODELS:
        set_model(name)
        r = out[name]
        r["ratio"] = round(r["trial_steps_per_s"] / r["physics_steps_per_s"], 3)
        r["newton_iterations_per_step"] = round(
            bench.solver_iterations_per_step(2 * sim_seconds), 2
        )
        r["physics_steps_per_s"] = round(r["physics_steps_per_s"])
        r["trial_steps_per_s"] = round(r["trial_steps_per_s"])
    set_model("as shipped")
    return out


def ablation(seeds: int, workers: int) -> dict[str, list[dict[str, Any]]]:
    out = {}
    for name in ("as shipped", "no dry friction"):
        init = None if name == "as shipped" else _without_dry_friction
        with ProcessPoolExecutor(max_workers=workers, initializer=init) as pool:
            summaries, _ = run_ablation(DEFAULTS, range(seeds), executor=pool)
        out[name] = [dataclasses.asdict(s) for s in summaries]
    return out


MODELS = ("as shipped", "islands on", "no dry friction")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim-seconds", type=float, default=5.0)
    parser.add_argument("--repeats", type=int, default=6)
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    result: dict[str, Any] = {"load_average_start": [round(x, 2) for x in os.getloadavg()]}
    result["rates"] = rates(args.sim_seconds, args.repeats)
    if args.seeds > 0:
        result["ablation"] = ablation(args.seeds, args.workers)
    result["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    result["mujoco"] = mujoco.__version__
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
