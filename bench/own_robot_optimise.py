"""A team's robot optimised from its scaled start: does it then walk 3 m in 8 of 10 seeds?

    PYTHONPATH=src python bench/own_robot_optimise.py --robot examples/robots/kid_big.toml
        [--trials 300] [--method pgrl] [--seed 0] [--workers 1]

One episode of ``--trials`` trials (at most 300 is the check's budget) of ``--method``
on the parameter set P1 with its ranges scaled to the robot, started from the
hand-tuned gait scaled to it; each trial walks 3 m in the nominal world (noise,
pushes, servo spread) and is scored by Sec. VI's fitness. Then the start gait and
the optimiser's recommendation each walk 10 fresh seeds (10000..10009, none of the
episode's) 3 m in the same world, and the script prints one JSON object: the
fitness of the recommendation as the optimiser estimated it, and for both gaits
how many of the 10 seeds reached 3 m, their falls and mean speed. Nothing is timed.
CPU: a 3 m trial is about 20 s of simulated time, about 1 s of one core; the whole
script about ``trials + 20`` trials.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt import params as gait_params
from gaitopt.definition.robot import robot_from_file
from gaitopt.definition.trial import TrialDefinition
from gaitopt.optim import registry
from gaitopt.optim.base import run
from gaitopt.sim.trial import run_trial

D_EXP_M = 3.0
CHECK_SEEDS = range(10_000, 10_010)


@dataclass(frozen=True)
class Walk:
    """``(x, rng) -> fitness``: one 3 m trial of the gait ``x`` (P1, scaled, in [0, 1])."""

    pset: gait_params.ParameterSet
    base: gait_params.GaitParams
    trial: TrialDefinition

    def __call__(self, x: np.ndarray, rng: np.random.Generator) -> float:
        gait = self.pset.to_physical(np.clip(x, 0.0, 1.0), self.base)
        return run_trial(gait, self.trial, int(rng.integers(2**62))).fitness


def walks(gait: gait_params.GaitParams, trial: TrialDefinition) -> dict[str, Any]:
    """The gait on the check's 10 seeds: reached, fell, mean speed (m/s)."""
    outcomes = [run_trial(gait, trial, seed) for seed in CHECK_SEEDS]
    return {
        "reached": sum(o.reached for o in outcomes),
        "fell": sum(o.fell for o in outcomes),
        "mean_speed_mps": round(float(np.mean([o.speed_mps for o in outcomes])), 4),
        "of": len(outcomes),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--robot", required=True, help="the robot description (TOML)")
    ap.add_argument("--trials", type=int, default=300, help="the episode's trials (<= 300)")
    ap.add_argument("--method", default="pgrl", help="the optimiser (gaitopt optimize --list)")
    ap.add_argument("--seed", type=int, default=0, help="seeds the optimiser and the noise")
    ap.add_argument("--workers", type=int, default=1, help="worker processes")
    args = ap.parse_args(argv)
    if not 1 <= args.trials <= 300:
        print(f"--trials must be in [1, 300], got {args.trials}", file=sys.stderr)
        return 2
    try:
        choice = robot_from_file(args.robot)
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 2
    scale = choice.gait_scale()
    pset = gait_params.ParameterSet("P1", gait_params.P1.names, scale)
    base = gait_params.scaled_defaults(scale)
    trial = TrialDefinition(robot=choice, d_exp_m=D_EXP_M)
    x0 = np.clip(pset.to_unit(base), 0.0, 1.0)
    optimizer = registry.create(
        args.method, n_dims=pset.n_dims, budget=args.trials, seed=args.seed, x0=x0
    )
    objective = Walk(pset, base, trial)
    if args.workers > 1:
        with ProcessPoolExecutor(args.workers) as pool:
            result = run(optimizer, objective, args.trials, executor=pool, noise_seed=args.seed)
    else:
        result = run(optimizer, objective, args.trials, noise_seed=args.seed)
    best = pset.to_physical(np.clip(result.recommendation.x, 0.0, 1.0), base)
    report = {
        "robot": choice.name,
        "method": args.method,
        "trials": result.n_trials,
        "recommended_mean_fitness": round(float(result.recommendation.mean_value), 4),
        "recommended": {k: round(v, 4) for k, v in best.as_dict().items()},
        "start_walks": walks(base, trial),
        "optimised_walks": walks(best, trial),
    }
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
