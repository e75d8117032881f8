"""Uniform random search, the paper's baseline: vectors U[0, 1]^N, three samples each.

With ``start_spread`` > 0 and a start vector x0 it searches around x0 instead: the
first vector is x0, every other x0 plus N(0, start_spread^2) per dimension, clipped
to the box (a team's random search from its hand-tuned gait).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from gaitopt.optim.base import (
    IDENTITY,
    OMIT_DEFAULT,
    BatchOptimizer,
    check_positive_int,
    check_unit_vector,
)


@dataclass(frozen=True)
class RandomSearchSettings:
    """Attributes:
    samples_per_vector: trials averaged per vector.
    batch: vectors drawn per batch (``batch * samples_per_vector`` trials).
    start_spread: 0 (the paper's): uniform in the box; > 0: around the start vector,
        this standard deviation per dimension (units of the box). Left out of a run's
        identity at 0, so runs from before it keep theirs.
    """

    samples_per_vector: int = 3
    batch: int = 10
    start_spread: float = field(default=0.0, metadata={IDENTITY: OMIT_DEFAULT})

    def __post_init__(self) -> None:
        check_positive_int(self.samples_per_vector, "samples_per_vector")
        check_positive_int(self.batch, "batch")
        v = self.start_spread
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v < 0:
            raise ValueError(f"start_spread must be a finite number >= 0, got {v!r}")


class RandomSearch(BatchOptimizer):
    """Uniform random search; recommends the best mean of a fully sampled vector."""

    kind = "random"

    def __init__(
        self,
        n_dims: int,
        *,
        seed: int,
        settings: RandomSearchSettings | None = None,
        x0: np.ndarray | None = None,
    ) -> None:
        """``x0`` (N,) in [0, 1]: the centre where ``start_spread`` > 0 (required there).

        Raises:
            ValueError: ``start_spread`` > 0 without ``x0``, or a bad ``x0``.
        """
        super().__init__(n_dims, seed=seed)
        self.settings = settings or RandomSearchSettings()
        self.min_recommend_samples = self.settings.samples_per_vector
        self.x0 = check_unit_vector(x0, n_dims)
        if self.settings.start_spread > 0.0 and self.x0 is None:
            raise ValueError("start_spread > 0 searches around a start vector: give x0")
        self._drawn = 0

    def _advance(self) -> None:
        spread = self.settings.start_spread
        for _ in range(self.settings.batch):
            if spread > 0.0 and self.x0 is not None and self._drawn == 0:
                x = self.x0.copy()
            elif spread > 0.0 and self.x0 is not None:
                step = self.rng.normal(0.0, spread, size=self.n_dims)
                x = np.clip(self.x0 + step, 0.0, 1.0)
            else:
                x = self.rng.uniform(0.0, 1.0, size=self.n_dims)
            self._drawn += 1
            self._want(x, 0, self.settings.samples_per_vector)

    def _record(self, key: Any, value: float) -> None:
        pass  # the archive holds everything random search needs

    def _algo_state(self) -> dict[str, Any]:
        return {"settings": asdict(self.settings), "drawn": self._drawn}

    def _load_algo_state(self, state: dict[str, Any]) -> None:
        self.settings = RandomSearchSettings(**state["settings"])
        self.min_recommend_samples = self.settings.samples_per_vector
        self._drawn = int(state.get("drawn", 0))
