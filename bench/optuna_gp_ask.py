"""Cost of one ask of Optuna's GP sampler at 100, 500 and 1000 trials, against a gait trial.

    nice python bench/optuna_gp_ask.py [--at 100 500 1000] [--asks 3] [--threads 1]

Does Optuna's GP sampler belong in the ``peers`` group? Only if its cost
per ask stays small against a trial's. The engine asks in the driver process; with
one sample per Optuna trial a 1000-trial episode makes 1000 asks.

What it does, in this one process:
- the trial: CPU seconds of the hand-tuned gait's trial on P1 (Fig. 2's trial
  settings, a walk of d_exp = 4.5 m, the dearest kind; falls are cheaper), the
  best of ``--trials`` seeds;
- the sampler: the ``optuna-gp`` adapter's sampler (seeded, noisy objective) on a
  study over [0, 1]^N, N = |P1|, filled with completed trials up to n - 1
  (``study.add_trials``, no asks), at vectors around the hand-tuned start (normal,
  sd 0.1, clipped) valued by the synthetic ``cliff`` problem (walks and falls); then
  ``--asks`` asks, each told its cliff value. Prints CPU and wall seconds per ask
  (median of the asks) and the ratio to the trial's CPU seconds.

torch runs on ``--threads`` threads (1: as on a 2-core machine whose cores run
the trials).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def trial_cpu_s(repeats: int) -> float:
    """CPU seconds of the hand-tuned gait's trial (best of ``repeats`` seeds)."""
    from gaitopt.experiments import config as cfg
    from gaitopt.experiments.objectives import make_objective, start_vector

    config = cfg.resolve("pgrl2").configurations[0]
    objective = make_objective(config)
    x0 = start_vector(config)
    assert x0 is not None
    objective(list(x0), 0)  # builds the model once
    costs = []
    for seed in range(1, repeats + 1):
        start = time.process_time()
        objective(list(x0), seed)
        costs.append(time.process_time() - start)
    return min(costs)


def ask_cost(n_trials: int, asks: int, n_dims: int, seed: int) -> tuple[float, float]:
    """Median (CPU s, wall s) of one GP ask with ``n_trials - 1`` completed trials."""
    import optuna

    from gaitopt.optim.problems import make_problem

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    problem = make_problem("cliff", n_dims)
    rng = np.random.default_rng(seed)
    dists = {f"x{j}": optuna.distributions.FloatDistribution(0.0, 1.0) for j in range(n_dims)}
    sampler = optuna.samplers.GPSampler(seed=seed, deterministic_objective=False)
    study = optuna.create_study(direction="maximize", sampler=sampler)
    xs = np.clip(problem.x_init + rng.normal(0.0, 0.1, (n_trials - 1, n_dims)), 0.0, 1.0)
    study.add_trials(
        [
            optuna.trial.create_trial(
                params={f"x{j}": float(v) for j, v in enumerate(x)},
                distributions=dists,
                value=float(problem(x, rng)),
            )
            for x in xs
        ]
    )
    cpu, wall = [], []
    for _ in range(asks):
        c0, w0 = time.process_time(), time.perf_counter()
        trial = study.ask(dists)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
        x = np.array([trial.params[f"x{j}"] for j in range(n_dims)])
        study.tell(trial, float(problem(x, rng)))
    return statistics.median(cpu), statistics.median(wall)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--at", type=int, nargs="+", default=[100, 500, 1000])
    parser.add_argument("--asks", type=int, default=3, help="asks timed at each size")
    parser.add_argument("--trials", type=int, default=3, help="gait trials timed")
    parser.add_argument("--threads", type=int, default=1, help="torch threads")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    import torch

    from gaitopt.params import P1

    torch.set_num_threads(args.threads)
    trial_s = trial_cpu_s(args.trials)
    print(f"gait trial (hand-tuned, P1, 4.5 m walk): {trial_s:.3f} CPU s")
    print(f"Optuna GP ask, N = {len(P1.names)}, torch threads = {args.threads}:")
    print(f"{'trials':>7} {'ask CPU s':>10} {'ask wall s':>11} {'ask / trial':>12}")
    for n in args.at:
        cpu, wall = ask_cost(n, args.asks, len(P1.names), args.seed)
        print(f"{n:>7} {cpu:>10.3f} {wall:>11.3f} {cpu / trial_s:>12.2f}")


if __name__ == "__main__":
    main()
