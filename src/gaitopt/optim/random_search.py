"""Uniform random search, the paper's baseline: vectors U[0, 1]^N, three samples each."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from gaitopt.optim.base import BatchOptimizer, check_positive_int


@dataclass(frozen=True)
class RandomSearchSettings:
    """Attributes:
    samples_per_vector: trials averaged per vector.
    batch: vectors drawn per batch (``batch * samples_per_vector`` trials).
    """

    samples_per_vector: int = 3
    batch: int = 10

    def __post_init__(self) -> None:
        check_positive_int(self.samples_per_vector, "samples_per_vector")
        check_positive_int(self.batch, "batch")


class RandomSearch(BatchOptimizer):
    """Uniform random search; recommends the best mean of a fully sampled vector."""

    kind = "random"

    def __init__(
        self, n_dims: int, *, seed: int, settings: RandomSearchSettings | None = None
    ) -> None:
        super().__init__(n_dims, seed=seed)
        self.settings = settings or RandomSearchSettings()
        self.min_recommend_samples = self.settings.samples_per_vector

    def _advance(self) -> None:
        for _ in range(self.settings.batch):
            x = self.rng.uniform(0.0, 1.0, size=self.n_dims)
            self._want(x, 0, self.settings.samples_per_vector)

    def _record(self, key: Any, value: float) -> None:
        pass  # the archive holds everything random search needs

    def _algo_state(self) -> dict[str, Any]:
        return {"settings": asdict(self.settings)}

    def _load_algo_state(self, state: dict[str, Any]) -> None:
        self.settings = RandomSearchSettings(**state["settings"])
        self.min_recommend_samples = self.settings.samples_per_vector
