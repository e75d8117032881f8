"""The ask/tell protocol every optimiser of gaitopt follows.

An optimiser searches the unit box [0, 1]^N and *maximises* a noisy fitness.

- ``ask(max_requests)`` returns a batch of :class:`Request` (at most
  ``max_requests`` of them) whose trials may run in parallel. The same vector may be
  asked again (re-sampling); each request is one trial and counts against the
  caller's budget.
- ``tell(request_id, value)`` reports one trial's fitness. Every request of a batch
  must be told (in any order) before the next ``ask``.
- ``recommend()`` returns the optimiser's current best vector, with the mean fitness
  and the number of samples that mean rests on.
- ``state_dict()`` / ``load_state_dict()`` save and restore the exact state
  (JSON-serialisable; the random generator's state included).

Same seed and same told values give the same requests: a run can be replayed from
its recorded results.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class Request:
    """One trial the optimiser wants evaluated.

    Attributes:
        id: unique within one optimiser run, increasing in the order asked.
        x: the parameter vector, shape (N,), every entry in [0, 1].
    """

    id: int
    x: np.ndarray


@dataclass(frozen=True)
class Recommendation:
    """The optimiser's best guess so far.

    Attributes:
        x: shape (N,), in [0, 1].
        mean_value: mean fitness of the trials of ``x`` (NaN if never evaluated).
        n_samples: how many trials that mean rests on.
    """

    x: np.ndarray
    mean_value: float
    n_samples: int


@runtime_checkable
class Optimizer(Protocol):
    """What the run loop, the experiment engine and the robot mode rely on."""

    n_dims: int

    def ask(self, max_requests: int) -> list[Request]: ...

    def tell(self, request_id: int, value: float) -> None: ...

    def recommend(self) -> Recommendation: ...

    def state_dict(self) -> dict[str, Any]: ...

    def load_state_dict(self, state: dict[str, Any]) -> None: ...
