"""What in TBPSA's search makes it lead at 200 trials where the best gaits are far.

TBPSA (Nevergrad) leads race-cma's presets at 200 trials on several synthetic problems
at N = 8 (docs/optimizers-measured.md). This benchmark rebuilds its search as a plain
(mu/mu, lambda) evolution strategy with self-adaptive step size (Beyer and Schwefel
2002, our own code: a few lines below) and takes one ingredient out at a time, beside
TBPSA itself and race-cma4, on the same problems, seeds and trial noise:

    python bench/tbpsa_recipe.py --problems cliff-far:8 cliff-stumbles:8 \\
        cliff-speed-noise:8 cliff-near:8

The recipe ("tbpsa-like"): lambda = 4 N candidates a generation, the best quarter
averaged with equal weights into the new mean, each candidate drawn with its own step
sigma_k = sigma exp(tau xi_k), tau = 1 / sqrt(2 N), the new sigma the geometric mean
of the selected ones' (self-adaptation), sigma0 = 1/6 of every range, candidates
reflected into the box, the recommendation the final mean (never walked as such).
Every row is a median over the seeds of the recommendation's noise-free value; the
seeds default to 100 .. 115, not the tables' 0 .. 19. Prints one markdown table.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass

import numpy as np

from gaitopt.optim.base import trial_seed
from gaitopt.optim.evaluate import optimize_problem
from gaitopt.optim.problems import Problem, make_problem, parse_problem_at
from gaitopt.optim.race_cma import reflect


@dataclass(frozen=True)
class Recipe:
    """One (mu/mu, lambda) evolution strategy.

    Attributes:
        popsize_per_dim: lambda / N.
        parent_share: mu / lambda.
        equal_weights: the parents averaged with equal weights; else CMA-ES's
            log-decreasing ones.
        sigma0_per_range: the first step's standard deviation per coordinate, in
            units of the box (None: race-cma4's, a step of expected length 0.2).
        self_adaptive: each candidate its own step, the parents' geometric mean kept;
            else sigma stays at sigma0.
    """

    popsize_per_dim: float = 4.0
    parent_share: float = 0.25
    equal_weights: bool = True
    sigma0_per_range: float | None = 1.0 / 6.0
    self_adaptive: bool = True


RECIPES: dict[str, Recipe] = {
    "tbpsa-like": Recipe(),
    "without self-adaptation": Recipe(self_adaptive=False),
    "log weights": Recipe(equal_weights=False),
    "best half": Recipe(parent_share=0.5),
    "race-cma4's first step": Recipe(sigma0_per_range=None),
}


def run_recipe(recipe: Recipe, prob: Problem, *, trials: int, seed: int) -> float:
    """The noise-free value of ``recipe``'s final mean after at most ``trials`` trials
    (whole generations only) of ``prob`` from its start; trial k's noise from
    ``trial_seed(seed, k)`` as in the synthetic table, the search's own draws from a
    generator of its own."""
    n = prob.n_dims
    rng = np.random.default_rng([seed, 7])
    lam = max(4, round(recipe.popsize_per_dim * n))
    mu = max(1, int(recipe.parent_share * lam))
    if recipe.equal_weights:
        weights = np.full(mu, 1.0 / mu)
    else:
        weights = math.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
        weights /= weights.sum()
    sigma = recipe.sigma0_per_range or 0.2 / math.sqrt(n)
    tau = 1.0 / math.sqrt(2.0 * n)
    m = prob.x_init.copy()
    told = 0
    while told + lam <= trials:
        steps = np.full(lam, sigma)
        if recipe.self_adaptive:
            steps = sigma * np.exp(tau * rng.standard_normal(lam))
        xs = reflect(m + steps[:, None] * rng.standard_normal((lam, n)))
        values = np.array(
            [prob(x, np.random.default_rng(trial_seed(seed, told + k))) for k, x in enumerate(xs)]
        )
        told += lam
        best = np.argsort(-values, kind="stable")[:mu]
        m = weights @ xs[best]
        if recipe.self_adaptive:
            sigma = float(np.exp(weights @ np.log(steps[best])))
    return prob.value(m)


def problem_at(text: str) -> tuple[str, int]:
    """``NAME:N`` -> (name, N), checked; argparse's type for ``--problems``."""
    try:
        return parse_problem_at(text, min_dims=2)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--problems", nargs="+", type=problem_at, required=True)
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--seeds", type=int, default=16)
    parser.add_argument("--first-seed", type=int, default=100)
    args = parser.parse_args(argv)
    if args.trials < 1 or args.seeds < 1:
        print("error: --trials and --seeds must be >= 1", file=sys.stderr)
        return 2
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    rows: dict[str, list[str]] = {"TBPSA (Nevergrad)": [], "race-cma4": []}
    rows.update({name: [] for name in RECIPES})
    for name, n in args.problems:
        prob = make_problem(name, n)
        peers = {
            "TBPSA (Nevergrad)": dict(method="nevergrad", optimizer="TBPSA", samples_per_vector=1),
            "race-cma4": dict(method="race-cma", preset="race-cma4"),
        }
        for label, config in peers.items():
            values = [
                optimize_problem(name, n_dims=n, trials=args.trials, seed=s, **config)["best_value"]
                for s in seeds
            ]
            rows[label].append(f"{np.median(values):.3f}")
        for label, recipe in RECIPES.items():
            values = [run_recipe(recipe, prob, trials=args.trials, seed=s) for s in seeds]
            rows[label].append(f"{np.median(values):.3f}")
        print(f"# {name} N {n} done", file=sys.stderr, flush=True)
    header = [f"{name} N = {n}" for name, n in args.problems]
    print(
        f"| {args.trials} trials, seeds {seeds.start}..{seeds.stop - 1} | "
        + " | ".join(header)
        + " |"
    )
    print("|---|" + "---|" * len(header))
    for label, cells in rows.items():
        print(f"| {label} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
