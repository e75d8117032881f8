"""How far race-cma's search goes and how well its race chooses, beside TBPSA.

Where a race-cma preset trails TBPSA at 200 trials (docs/optimizers-measured.md), the
loss lies either in the search (its mean stops short of the best gaits) or in the
race (it recommends a worse vector than one it tracked). For every problem and seed
this runs the preset and TBPSA on the same trial noise and prints the medians of the
noise-free value of:

- race-cma's recommendation;
- the best vector it tracked (the means it walked, the start, the average of the last
  half of the means: the best its race could have chosen);
- its search's mean when the race begins;
- TBPSA's recommendation;

and, on the cliff problems (which have a speed direction ``d`` from the start), where
the mean at the race and TBPSA's recommendation lie: ``along`` = (x - x_init) . d and
``beside`` = |x - x_init - along d|, in box units.

    python bench/race_cma_reach.py --problems cliff-far:8 cliff-stumbles:8 \\
        cliff-speed-noise:8

Seeds 0 .. 19 by default (the synthetic tables' own, so the recommendations are those
of the tables); about 10 s for the three problems above.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

import numpy as np

from gaitopt.optim import registry
from gaitopt.optim.base import run
from gaitopt.optim.evaluate import optimize_problem
from gaitopt.optim.problems import Problem, make_problem, parse_problem_at


@dataclass(frozen=True)
class Reach:
    """One race-cma run, noise-free values and the mean where the race began (N,)."""

    recommended: float
    best_tracked: float
    mean_at_race: float
    mean_at_race_x: np.ndarray


def placement(prob: Problem, x: np.ndarray) -> tuple[float, float] | None:
    """(along, beside) of ``x`` (N,) from the start, along the problem's speed direction
    and at right angles to it (box units); None for a problem without a direction."""
    direction = getattr(prob, "direction", None)
    if direction is None:
        return None
    offset = np.asarray(x, dtype=float) - prob.x_init
    along = float(offset @ direction)
    return along, float(np.linalg.norm(offset - along * direction))


def race_cma_reach(prob: Problem, preset: str, *, trials: int, seed: int) -> Reach:
    """Run race-cma's ``preset`` on ``prob`` as the synthetic table does (same trial
    noise), noting its search's mean when the race begins."""
    opt = registry.create(
        "race-cma", n_dims=prob.n_dims, budget=trials, seed=seed, x0=prob.x_init, preset=preset
    )
    at_race: list[np.ndarray] = []

    def note_race(_progress: object) -> None:
        if opt.phase == "race" and not at_race:  # the race leaves the distribution as it was
            at_race.append(opt.dist.m.copy())

    result = run(opt, prob, trials, noise_seed=seed, progress=note_race)
    m = at_race[0] if at_race else opt.dist.m.copy()
    return Reach(
        recommended=prob.value(result.recommendation.x),
        best_tracked=max(prob.value(x) for x in opt.tracked_x),
        mean_at_race=prob.value(m),
        mean_at_race_x=m,
    )


def problem_at(text: str) -> tuple[str, int]:
    """``NAME:N`` -> (name, N), checked; argparse's type for ``--problems``."""
    try:
        return parse_problem_at(text, min_dims=1)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _median_place(places: list[tuple[float, float] | None]) -> str:
    if any(p is None for p in places):
        return "-"
    along = np.median([p[0] for p in places if p is not None])
    beside = np.median([p[1] for p in places if p is not None])
    return f"{along:.2f} / {beside:.2f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--problems", nargs="+", type=problem_at, required=True)
    parser.add_argument("--preset", default="race-cma5", choices=registry.presets("race-cma"))
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=0)
    args = parser.parse_args(argv)
    if args.trials < 1 or args.seeds < 1:
        print("error: --trials and --seeds must be >= 1", file=sys.stderr)
        return 2
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    print(
        f"| {args.trials} trials, seeds {seeds.start}..{seeds.stop - 1} | {args.preset} "
        "recommends | best it tracked | its mean at the race | TBPSA recommends | "
        "mean at the race: along / beside | TBPSA's: along / beside |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, n in args.problems:
        prob = make_problem(name, n)
        reaches = [race_cma_reach(prob, args.preset, trials=args.trials, seed=s) for s in seeds]
        tbpsa = [
            np.asarray(
                optimize_problem(
                    name,
                    n_dims=n,
                    method="nevergrad",
                    trials=args.trials,
                    seed=s,
                    optimizer="TBPSA",
                    samples_per_vector=1,
                )["best_x"]
            )
            for s in seeds
        ]
        cells = [
            np.median([r.recommended for r in reaches]),
            np.median([r.best_tracked for r in reaches]),
            np.median([r.mean_at_race for r in reaches]),
            np.median([prob.value(x) for x in tbpsa]),
        ]
        print(
            f"| {name} N = {n} | "
            + " | ".join(f"{c:.3f}" for c in cells)
            + f" | {_median_place([placement(prob, r.mean_at_race_x) for r in reaches])}"
            + f" | {_median_place([placement(prob, x) for x in tbpsa])} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
