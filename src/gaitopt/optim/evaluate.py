"""One optimiser on one synthetic problem: the unit of the CLI and of the benchmark."""

from __future__ import annotations

import json
import lzma
import time
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt.optim import registry
from gaitopt.optim.base import run
from gaitopt.optim.problems import make_problem

TOP_K = 10
"""K of the paper's protocol: the K best distinct vectors of an episode are re-evaluated."""


def top_by_mean(trials: list[tuple[np.ndarray, float]], k: int) -> list[np.ndarray]:
    """The ``k`` distinct vectors of highest plain mean over their trials (shape (N,) each).

    The choice the paper's protocol makes (``gaitopt.experiments.protocol``): ties by
    more samples, then by the earlier first trial.
    """
    groups: dict[bytes, tuple[np.ndarray, list[float], int]] = {}
    for i, (x, v) in enumerate(trials):
        key = np.asarray(x, dtype=float).tobytes()
        groups.setdefault(key, (np.asarray(x, dtype=float), [], i))[1].append(v)
    ranked = sorted(groups.values(), key=lambda g: (-float(np.mean(g[1])), -len(g[1]), g[2]))
    return [x for x, _, _ in ranked[:k]]


def optimize_problem(
    problem: str,
    *,
    n_dims: int,
    method: str,
    trials: int,
    seed: int,
    preset: str | None = None,
    executor: Executor | None = None,
    **settings: Any,
) -> dict[str, Any]:
    """Run ``method`` on the synthetic ``problem`` for ``trials`` trials.

    The optimiser and the trials' noise are both seeded from ``seed``; every method
    starts from ``problem.x_init`` where it uses a start vector.

    Returns a JSON-ready dict: ``best_x`` (the recommendation, list of N floats),
    ``best_value`` (its noise-free value), ``mean_value`` / ``n_samples`` /
    ``std_error`` (the optimiser's own estimate; std_error None where it gives
    none), ``trials`` (counted), ``start_value`` (noise-free value of
    ``x_init``), ``top_k_values`` (noise-free values of the ``TOP_K`` vectors the
    paper's protocol would re-evaluate, :func:`top_by_mean`), ``seconds``, and
    the names used.
    """
    prob = make_problem(problem, n_dims)
    opt = registry.create(
        method, n_dims=n_dims, budget=trials, seed=seed, x0=prob.x_init, preset=preset, **settings
    )
    t0 = time.perf_counter()
    result = run(opt, prob, trials, executor=executor, noise_seed=seed)
    rec = result.recommendation
    top = top_by_mean([(t.x, t.value) for t in result.trials], TOP_K)
    return {
        "problem": problem,
        "dim": n_dims,
        "method": method,
        "preset": preset,
        "settings": settings,
        "seed": seed,
        "trials": result.n_trials,
        "best_x": [float(v) for v in rec.x],
        "best_value": prob.value(rec.x),
        "mean_value": None if rec.mean_value != rec.mean_value else rec.mean_value,
        "n_samples": rec.n_samples,
        "std_error": None if rec.std_error != rec.std_error else rec.std_error,
        "start_value": prob.value(prob.x_init),
        "top_k_values": [prob.value(x) for x in top],
        "seconds": time.perf_counter() - t0,
    }


def read_records(path: Path | str) -> list[dict[str, Any]]:
    """The records of :func:`optimize_problem` stored one JSON object a line in ``path``
    (the synthetic bench's ``--out``; xz-compressed where the name ends in ``.xz``)."""
    path = Path(path)
    text = lzma.open(path, "rt").read() if path.suffix == ".xz" else path.read_text()
    return [json.loads(line) for line in text.splitlines()]
