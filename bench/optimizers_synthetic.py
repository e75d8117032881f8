"""The table of issue 3: median noise-free value of each optimiser's recommendation.

Every configuration runs ``--trials`` trials on each synthetic problem for seeds
0 .. ``--seeds``-1, in this one process (serial: the machine is shared). A
configuration is ``METHOD[:PRESET][,KEY=VALUE...]``, e.g. ``pgrl:pgrl2,eta_unit=box``.

    python bench/optimizers_synthetic.py --out runs/bench.json --markdown

Prints one markdown table: rows = configurations, columns = problems, cells =
median [25 %, 75 %] of the noise-free value of the final recommendation.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from gaitopt.optim.evaluate import optimize_problem
from gaitopt.optim.problems import problem_names

DEFAULT_CONFIGS = [
    "random",
    "pgrl:pgrl",
    "pgrl:pgrl-ss",
    "pgrl:pgrl-as",
    "pgrl:pgrl1",
    "pgrl:pgrl2",
    "pso:pso1",
    "pso:pso2",
    "cmaes",
    "nevergrad",
    "optuna-tpe",
    "optuna-gp",
]


def parse_config(text: str) -> tuple[str, str | None, dict[str, object]]:
    """``METHOD[:PRESET][,KEY=VALUE...]`` -> (method, preset, settings)."""
    head, *pairs = text.split(",")
    method, _, preset = head.partition(":")
    settings: dict[str, object] = {}
    for pair in pairs:
        key, _, raw = pair.partition("=")
        try:
            settings[key] = json.loads(raw)
        except json.JSONDecodeError:
            settings[key] = raw
    return method, preset or None, settings


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--problems", nargs="+", default=problem_names())
    ap.add_argument("--configs", nargs="+", default=DEFAULT_CONFIGS)
    ap.add_argument("--dim", type=int, default=8)
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--out", type=Path, help="write every run's result here (JSON lines)")
    args = ap.parse_args(argv)

    rows: dict[str, dict[str, list[float]]] = {}
    seconds: dict[str, float] = {}
    out = args.out.open("a") if args.out else None
    for config in args.configs:
        method, preset, settings = parse_config(config)
        rows[config] = {}
        seconds[config] = 0.0
        for problem in args.problems:
            values = []
            for seed in range(args.seeds):
                res = optimize_problem(
                    problem,
                    n_dims=args.dim,
                    method=method,
                    trials=args.trials,
                    seed=seed,
                    preset=preset,
                    **settings,
                )
                assert res["trials"] == args.trials, res
                values.append(res["best_value"])
                seconds[config] += res["seconds"]
                if out:
                    out.write(json.dumps({"config": config, **res}) + "\n")
                    out.flush()
            rows[config][problem] = values
            print(
                f"# {time.strftime('%H:%M:%S')} {config} {problem}: median {np.median(values):.4g}",
                file=sys.stderr,
                flush=True,
            )

    print(
        f"N = {args.dim}, {args.trials} trials, seeds 0..{args.seeds - 1}; "
        "median [25 %, 75 %] of the noise-free value of the recommendation\n"
    )
    print("| configuration | " + " | ".join(args.problems) + " | s/run |")
    print("|---" * (len(args.problems) + 2) + "|")
    for config, per_problem in rows.items():
        cells = []
        for problem in args.problems:
            q25, q50, q75 = np.percentile(per_problem[problem], [25, 50, 75])
            cells.append(f"{q50:.3g} [{q25:.3g}, {q75:.3g}]")
        per_run = seconds[config] / (args.seeds * len(args.problems))
        print(f"| {config} | " + " | ".join(cells) + f" | {per_run:.2g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
