"""A tiny optimiser and a synthetic objective for the engine's tests (not in src)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt.experiments.config import Configuration, OptimizerSpec, ProblemSpec, ProtocolSpec
from gaitopt.experiments.executors import SerialExecutor
from gaitopt.optim.base import Recommendation, Request


class TinyOptimizer:
    """Hill climbing in batches: 3 perturbations of the best, each sampled twice."""

    def __init__(self, n_dims: int, seed: int, budget: int) -> None:
        self.n_dims = n_dims
        self.rng = np.random.default_rng(seed)
        self.best = np.full(n_dims, 0.5)
        self.best_mean = -np.inf
        self.next_id = 0
        self.open: dict[int, np.ndarray] = {}
        self.values: dict[bytes, list[float]] = {}

    def ask(self, max_requests: int) -> list[Request]:
        assert not self.open, "ask before every request was told"
        out = []
        for _ in range(3):
            x = np.clip(self.best + self.rng.normal(0, 0.1, self.n_dims), 0, 1)
            for _ in range(2):
                if len(out) < max_requests:
                    out.append(Request(self.next_id, x))
                    self.open[self.next_id] = x
                    self.next_id += 1
        return out

    def tell(self, request_id: int, value: float) -> None:
        x = self.open.pop(request_id)
        vals = self.values.setdefault(x.tobytes(), [])
        vals.append(value)
        if not self.open:
            for key, v in self.values.items():
                if np.mean(v) > self.best_mean:
                    self.best_mean = float(np.mean(v))
                    self.best = np.frombuffer(key)
            self.values = {}

    def recommend(self) -> Recommendation:
        return Recommendation(self.best.copy(), self.best_mean, 2)

    def state_dict(self) -> dict[str, Any]:
        return {"best": self.best.tolist(), "next_id": self.next_id}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        raise NotImplementedError


def tiny_factory(config: Configuration, episode: int) -> TinyOptimizer:
    from gaitopt.experiments.seeds import optimizer_seed

    return TinyOptimizer(
        config.n_dims, optimizer_seed(config.seed, config.name, episode), config.budget_trials
    )


@dataclass(frozen=True)
class NoisySphere:
    """f(x) = 2 - |x - 0.7|^2 + noise, picklable (a module-level class)."""

    n_dims: int = 3
    noise_sd: float = 0.05

    def __call__(self, x: list[float], seed: int) -> dict[str, Any]:
        rng = np.random.default_rng(seed)
        value = 2.0 - float(np.sum((np.asarray(x) - 0.7) ** 2)) + rng.normal(0, self.noise_sd)
        return {"fitness": value}

    def physical(self, x: Any) -> None:
        return None

    def check(self) -> None:
        pass


def tiny_config(
    name: str = "tiny",
    budget: int = 24,
    episodes: int = 2,
    top_k: int = 3,
    reevals: int = 2,
    seed: int = 0,
) -> Configuration:
    return Configuration(
        name=name,
        optimizer=OptimizerSpec("tiny"),
        budget_trials=budget,
        problem=ProblemSpec("sphere", 3),
        protocol=ProtocolSpec(episodes, top_k, reevals),
        start="random",
        seed=seed,
    )


class Stop(Exception):
    """What :class:`StopAfter` raises."""


class StopAfter(SerialExecutor):
    """Runs ``n`` trials, then raises as a killed driver would stop."""

    def __init__(self, n: int) -> None:
        super().__init__()
        self.n = n

    def wait(self):
        self.n -= 1
        if self.n < 0:
            raise Stop
        return super().wait()
