"""Trial outcomes to the bit, written to a file: run it on two checkouts and compare.

    python bench/trial_outcomes.py OUT.json [--seeds 30]
    cmp before.json after.json   # identical files: identical outcomes

For a change that must not change any result (the trial loop's speed-ups): at 3 and
6 physics steps per tick and each seed 0..``--seeds``-1, the default gait and one
random P1 gait (uniform in P1's box, drawn from seed ``1000 + seed``) run a default
trial; every ``TrialOutcome`` field but ``wall_s`` is written, floats as
``float.hex`` (exact), plus the whole trace of one 5 s trial with pushes. Prints how
the trials ended.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from gaitopt.params import DEFAULTS, P1
from gaitopt.sim.trial import TrialDefinition, TrialTrace, run_trial

STEPS_PER_TICK = (3, 6)


def exact(outcome: dict) -> dict:
    """An outcome's fields with floats as hex strings (``wall_s`` left out)."""
    return {
        key: value.hex() if isinstance(value, float) else value
        for key, value in outcome.items()
        if key != "wall_s"
    }


def outcomes(n_seeds: int) -> dict[str, object]:
    result: dict[str, object] = {}
    for steps in STEPS_PER_TICK:
        settings = TrialDefinition(physics_steps_per_tick=steps)
        for seed in range(n_seeds):
            unit = np.random.default_rng(1000 + seed).random(P1.n_dims)
            for name, params in (("default", DEFAULTS), ("random P1", P1.to_physical(unit))):
                outcome = run_trial(params, settings, seed).as_dict()
                result[f"{steps} steps, seed {seed}, {name}"] = exact(outcome)
    trace = TrialTrace()
    run_trial(DEFAULTS, TrialDefinition(time_limit_s=5.0, d_exp_m=100.0), 7, trace=trace)
    result["trace, seed 7"] = repr(vars(trace))  # repr of a float is exact
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="the JSON file to write")
    parser.add_argument("--seeds", type=int, default=30)
    args = parser.parse_args()
    if args.seeds < 1:
        parser.error("--seeds must be at least 1")
    result = outcomes(args.seeds)
    args.out.write_text(json.dumps(result, indent=0, sort_keys=True) + "\n")
    endings = Counter(o["reason"] for o in result.values() if isinstance(o, dict))
    print(f"{sum(endings.values())} trials: {dict(sorted(endings.items()))}; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
