"""The ask/tell protocol every optimiser of gaitopt follows, and the run loop.

An optimiser searches the unit box [0, 1]^N and *maximises* a noisy fitness.

- ``ask(max_requests)`` returns a batch of :class:`Request` (at most
  ``max_requests`` of them) whose trials may run in parallel. The same vector may be
  asked again (re-sampling); each request is one trial and counts against the
  caller's budget.
- ``tell(request_id, value)`` reports one trial's fitness. Every request of a batch
  must be told (in any order) before the next ``ask``.
- ``recommend()`` returns the optimiser's current best vector, with the mean fitness
  and the number of samples that mean rests on.
- ``own_recommendation()`` (optional): what the algorithm itself hands over where that
  is not ``recommend()`` (PGRL: its current policy; PSO: its global best);
  :func:`own_recommendation` falls back to ``recommend()``.
- ``state_dict()`` / ``load_state_dict()`` save and restore the exact state
  (JSON-serialisable; the random generator's state included).

Same seed and same told values give the same requests: a run can be replayed from
its recorded results.

Besides the protocol this module holds :class:`BatchOptimizer`, the small state
machine our own optimisers share (a queue of wanted trials, the pending batch, an
archive of every evaluated vector), and :func:`run`, the loop that drives any
optimiser on an objective for an exact trial budget through any
:class:`concurrent.futures.Executor`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from concurrent.futures import Executor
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
        mean_value: mean fitness of the trials of ``x`` (NaN if never evaluated);
            for ``race-cma`` its fall-aware estimate of the expected fitness.
        n_samples: how many trials that mean rests on.
        std_error: standard error of ``mean_value`` (NaN where the optimiser does
            not estimate one).
    """

    x: np.ndarray
    mean_value: float
    n_samples: int
    std_error: float = math.nan


@runtime_checkable
class Optimizer(Protocol):
    """What the run loop, the experiment engine and the robot mode rely on."""

    n_dims: int

    def ask(self, max_requests: int) -> list[Request]: ...

    def tell(self, request_id: int, value: float) -> None: ...

    def recommend(self) -> Recommendation: ...

    def state_dict(self) -> dict[str, Any]: ...

    def load_state_dict(self, state: dict[str, Any]) -> None: ...

    @property
    def pending_requests(self) -> list[Request]:
        """The asked but not yet told requests (robot mode tells the recorded ones)."""
        ...

    def stage(self) -> str | None:
        """Where the search stands, in words (None: nothing to add to the counts)."""
        ...


def own_recommendation(optimizer: Optimizer) -> Recommendation:
    """The optimiser's output as its own algorithm defines it: its
    ``own_recommendation()`` where it has one (PGRL: the current policy, PSO: the
    swarm's global best), else ``recommend()`` (random search, race-cma and the peers,
    whose recommendation is already their own rule)."""
    own = getattr(optimizer, "own_recommendation", None)
    return own() if callable(own) else optimizer.recommend()


# --------------------------------------------------------------------------- helpers


IDENTITY = "identity"
"""Metadata key of a settings field: how a run's identity stores it."""

OMIT_DEFAULT = "omit-default"
"""A settings field (metadata ``{IDENTITY: OMIT_DEFAULT}``) that a run's identity leaves
out at its default value, so that runs stored before the field existed keep theirs."""


def identity_settings(settings: Any) -> dict[str, Any]:
    """``dataclasses.asdict(settings)`` less the fields marked :data:`OMIT_DEFAULT`
    that hold their default (what a run's identity stores of its optimiser)."""
    out = dataclasses.asdict(settings)
    for f in dataclasses.fields(settings):
        if f.metadata.get(IDENTITY) == OMIT_DEFAULT and out[f.name] == f.default:
            del out[f.name]
    return out


def check_unit_vector(x: np.ndarray | None, n_dims: int, *, name: str = "x0") -> np.ndarray | None:
    """Validate an optional start vector: shape (n_dims,), finite, inside [0, 1].

    Returns a float64 copy, or None when ``x`` is None. Raises ValueError otherwise.
    """
    if x is None:
        return None
    arr = np.asarray(x, dtype=float).copy()
    if arr.shape != (n_dims,):
        raise ValueError(f"{name} must have shape ({n_dims},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    if np.any(arr < 0.0) or np.any(arr > 1.0):
        raise ValueError(f"{name} must lie in [0, 1]^N, got {arr.tolist()}")
    return arr


def check_positive_int(value: int, name: str) -> int:
    """Raise ValueError unless ``value`` is an int >= 1 (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def trial_seed(noise_seed: int, trial_index: int) -> np.random.SeedSequence:
    """The seed of trial number ``trial_index`` (0-based) of a run seeded ``noise_seed``.

    A trial's noise depends only on these two numbers, so serial and parallel
    evaluation, and a resumed run, see the same noise.
    """
    return np.random.SeedSequence([int(noise_seed), int(trial_index)])


class Archive:
    """Every evaluated vector with the sum and count of its trials.

    Vectors are matched exactly (bit for bit), which is what re-sampling produces.
    Used for recommendations: the best mean among vectors with enough samples.
    """

    def __init__(self) -> None:
        self._index: dict[bytes, int] = {}
        self._xs: list[np.ndarray] = []
        self._sums: list[float] = []
        self._counts: list[int] = []

    def add(self, x: np.ndarray, value: float) -> None:
        """Record one trial of ``x`` (shape (N,)) with fitness ``value``."""
        key = np.ascontiguousarray(x, dtype=float).tobytes()
        i = self._index.get(key)
        if i is None:
            i = len(self._xs)
            self._index[key] = i
            self._xs.append(np.array(x, dtype=float))
            self._sums.append(0.0)
            self._counts.append(0)
        self._sums[i] += float(value)
        self._counts[i] += 1

    def stats(self, x: np.ndarray) -> tuple[float, int]:
        """(mean, count) of the trials of ``x``; (NaN, 0) if never evaluated."""
        i = self._index.get(np.ascontiguousarray(x, dtype=float).tobytes())
        if i is None:
            return math.nan, 0
        return self._sums[i] / self._counts[i], self._counts[i]

    def __len__(self) -> int:
        return len(self._xs)

    def best(self, min_samples: int) -> tuple[np.ndarray, float, int] | None:
        """The vector of highest mean among those with >= ``min_samples`` trials.

        When none has that many, the highest mean among the most-sampled ones.
        Ties go to the vector evaluated first. None when the archive is empty.
        """
        if not self._xs:
            return None
        counts = np.asarray(self._counts)
        means = np.asarray(self._sums) / counts
        eligible = counts >= min_samples
        if not np.any(eligible):
            eligible = counts == counts.max()
        i = int(np.argmax(np.where(eligible, means, -np.inf)))
        return self._xs[i].copy(), float(means[i]), int(counts[i])

    def state_dict(self) -> dict[str, Any]:
        return {
            "xs": [x.tolist() for x in self._xs],
            "sums": list(self._sums),
            "counts": list(self._counts),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.__init__()
        for x, s, c in zip(state["xs"], state["sums"], state["counts"], strict=True):
            arr = np.asarray(x, dtype=float)
            self._index[arr.tobytes()] = len(self._xs)
            self._xs.append(arr)
            self._sums.append(float(s))
            self._counts.append(int(c))


# ----------------------------------------------------------------- shared machinery


class BatchOptimizer:
    """Base class of our optimisers: the ask/tell bookkeeping, none of the maths.

    A subclass implements :meth:`_advance`, called by ``ask`` whenever every wanted
    trial has been told: it digests the finished round and queues the next one with
    :meth:`_want`. Each wanted trial carries a JSON-serialisable ``key`` that routes
    its value to :meth:`_record`. Because ``ask`` only hands out the front of the
    queue, asking for fewer trials than the optimiser wants never changes what it
    will ask for later.

    Subclasses keep their own state in :meth:`_algo_state` / :meth:`_load_algo_state`
    (plain JSON types) and draw every random number from ``self.rng``.
    """

    #: name written into ``state_dict()["type"]``, checked on load.
    kind: str = "batch"
    #: trials a vector needs before it may be recommended.
    min_recommend_samples: int = 3

    def __init__(self, n_dims: int, *, seed: int) -> None:
        self.n_dims = check_positive_int(n_dims, "n_dims")
        self.rng = np.random.default_rng(seed)
        self.n_told = 0
        self._next_id = 0
        self._queue: list[tuple[np.ndarray, Any]] = []
        self._pending: dict[int, tuple[np.ndarray, Any]] = {}
        self.archive = Archive()

    # -- protocol ------------------------------------------------------------------

    def ask(self, max_requests: int) -> list[Request]:
        """Up to ``max_requests`` trials; the rest of a wanted batch comes next time."""
        max_requests = check_positive_int(max_requests, "max_requests")
        if self._pending:
            raise RuntimeError(
                f"{len(self._pending)} request(s) not told yet: "
                "tell every request of a batch before the next ask"
            )
        if not self._queue:
            self._advance()
            if not self._queue:
                return []
        batch, self._queue = self._queue[:max_requests], self._queue[max_requests:]
        requests = []
        for x, key in batch:
            rid = self._next_id
            self._next_id += 1
            self._pending[rid] = (x, key)
            requests.append(Request(rid, x.copy()))
        return requests

    def tell(self, request_id: int, value: float) -> None:
        """Report the fitness of one asked trial. NaN and infinities are refused."""
        if request_id not in self._pending:
            raise KeyError(f"request {request_id} is not pending (never asked or already told)")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"fitness of request {request_id} must be finite, got {value}")
        x, key = self._pending.pop(request_id)
        self.n_told += 1
        self.archive.add(x, value)
        self._record(key, value)

    def stage(self) -> str | None:
        """Where the search stands, in words for the person running the trials (``gaitopt
        robot status``); None where the optimiser has nothing to add to the counts."""
        return None

    def recommend(self) -> Recommendation:
        """Best mean among vectors with >= ``min_recommend_samples`` trials."""
        best = self.archive.best(self.min_recommend_samples)
        if best is None:
            x = self._fallback_x()
            return Recommendation(x, math.nan, 0)
        return Recommendation(*best)

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue exactly; plain JSON types only."""
        return {
            "type": self.kind,
            "n_dims": self.n_dims,
            "rng": self.rng.bit_generator.state,
            "n_told": self.n_told,
            "next_id": self._next_id,
            "queue": [[x.tolist(), key] for x, key in self._queue],
            "pending": [[rid, x.tolist(), key] for rid, (x, key) in self._pending.items()],
            "archive": self.archive.state_dict(),
            "algo": self._algo_state(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore a :meth:`state_dict` (also after a JSON round trip)."""
        if state.get("type") != self.kind:
            raise ValueError(f"state is of type {state.get('type')!r}, expected {self.kind!r}")
        if int(state["n_dims"]) != self.n_dims:
            raise ValueError(f"state has n_dims={state['n_dims']}, optimiser has {self.n_dims}")
        self.rng.bit_generator.state = state["rng"]
        self.n_told = int(state["n_told"])
        self._next_id = int(state["next_id"])
        self._queue = [(np.asarray(x, dtype=float), key) for x, key in state["queue"]]
        self._pending = {
            int(rid): (np.asarray(x, dtype=float), key) for rid, x, key in state["pending"]
        }
        self.archive.load_state_dict(state["archive"])
        self._load_algo_state(state["algo"])

    # -- extras --------------------------------------------------------------------

    @property
    def pending_requests(self) -> list[Request]:
        """The asked but not yet told requests (e.g. to re-run them after a resume)."""
        return [Request(rid, x.copy()) for rid, (x, _) in sorted(self._pending.items())]

    # -- for subclasses ------------------------------------------------------------

    def _want(self, x: np.ndarray, key: Any, times: int = 1) -> None:
        """Queue ``times`` trials of ``x`` (shape (N,)), each routed by ``key``."""
        x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
        for _ in range(times):
            self._queue.append((x, key))

    def _advance(self) -> None:
        raise NotImplementedError

    def _record(self, key: Any, value: float) -> None:
        raise NotImplementedError

    def _fallback_x(self) -> np.ndarray:
        return np.full(self.n_dims, 0.5)

    def _algo_state(self) -> dict[str, Any]:
        return {}

    def _load_algo_state(self, state: dict[str, Any]) -> None:
        pass


# ------------------------------------------------------------------------ run loop

Objective = Callable[[np.ndarray, np.random.Generator], float]


@dataclass(frozen=True)
class Trial:
    """One evaluated trial of a run: its index in the run, the request, the fitness."""

    index: int  # position in the episode (trial_offset + position in this run)
    request_id: int
    x: np.ndarray
    value: float


@dataclass(frozen=True)
class Progress:
    """Passed to the progress callback after every batch."""

    trials_done: int
    budget: int
    recommendation: Recommendation


@dataclass(frozen=True)
class RunResult:
    """What :func:`run` returns.

    Attributes:
        recommendation: the optimiser's recommendation at the end.
        trials: every trial in the order evaluated (``len(trials)`` trials counted).
        stopped_early: True when the progress callback asked to stop, or the
            optimiser had nothing more to ask, before the budget was spent.
    """

    recommendation: Recommendation
    trials: list[Trial]
    stopped_early: bool

    @property
    def n_trials(self) -> int:
        return len(self.trials)


def _evaluate(objective: Objective, x: np.ndarray, seed: np.random.SeedSequence) -> float:
    """One trial; module level so a process pool can pickle it."""
    return float(objective(x, np.random.default_rng(seed)))


def run(
    optimizer: Optimizer,
    objective: Objective,
    budget: int,
    *,
    executor: Executor | None = None,
    noise_seed: int = 0,
    trial_offset: int = 0,
    progress: Callable[[Progress], bool | None] | None = None,
) -> RunResult:
    """Run ``optimizer`` on ``objective`` for exactly ``budget`` trials.

    Args:
        optimizer: any :class:`Optimizer`; it may already have been run (resume):
            its trials so far are not counted against ``budget``.
        objective: ``objective(x, rng) -> fitness`` with ``x`` of shape (N,) in
            [0, 1]; draws its noise from ``rng`` only. Must be picklable for a
            process pool.
        budget: trials to spend (every trial counts, re-samples included).
        executor: evaluates each batch in parallel when given (threads,
            processes, Dask's executor); serial otherwise. The result does not
            depend on it: trial ``k`` draws its noise from
            ``trial_seed(noise_seed, trial_offset + k)``.
        noise_seed: seeds the trials' noise.
        trial_offset: index of this run's first trial (when resuming a run that
            already spent ``trial_offset`` trials, so the noise continues).
        progress: called after every batch; returning True stops the run early.

    Returns:
        :class:`RunResult` with exactly ``budget`` trials unless stopped early.
    """
    budget = check_positive_int(budget, "budget")
    trials: list[Trial] = []
    stopped_early = False
    while len(trials) < budget:
        requests = optimizer.ask(budget - len(trials))
        if not requests:
            stopped_early = True
            break
        if len(requests) > budget - len(trials):
            raise RuntimeError(
                f"optimiser returned {len(requests)} requests for {budget - len(trials)} asked"
            )
        first = len(trials)
        seeds = [trial_seed(noise_seed, trial_offset + first + k) for k in range(len(requests))]
        if executor is None:
            values = [_evaluate(objective, r.x, s) for r, s in zip(requests, seeds, strict=True)]
        else:
            futures = [
                executor.submit(_evaluate, objective, r.x, s)
                for r, s in zip(requests, seeds, strict=True)
            ]
            values = [f.result() for f in futures]
        for k, (request, value) in enumerate(zip(requests, values, strict=True)):
            optimizer.tell(request.id, value)
            trials.append(Trial(trial_offset + first + k, request.id, request.x, value))
        if progress is not None and progress(Progress(len(trials), budget, optimizer.recommend())):
            stopped_early = len(trials) < budget
            break
    return RunResult(optimizer.recommend(), trials, stopped_early)
