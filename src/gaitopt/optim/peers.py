"""Adapters for the optimisers a user would reach for instead: CMA-ES, Optuna, Nevergrad.

Each adapter wraps a third-party ask/tell optimiser into our protocol. The library
is imported lazily, when an adapter is built; it is an optional extra::

    pip install -e '.[peers]'   # cma, optuna (TPE and GP; GP needs torch), nevergrad

A missing library raises :class:`MissingExtraError` naming the extra.

Common rules (the same protocol as ours, Sec. VIII):

- Each vector the library proposes is evaluated ``samples_per_vector`` (3) times
  and the library is told the mean (negated for the minimisers) once the whole
  batch is told; so the tell order inside a batch does not matter.
- ``x0`` (the hand-tuned start) is CMA-ES's initial mean, Nevergrad's initial
  value and Optuna's first enqueued trial.
- The recommendation is the library's own (CMA-ES: the distribution mean
  ``xfavorite``; Optuna: its best trial; Nevergrad: ``provide_recommendation``),
  clipped to the box, with our mean and count of its trials (NaN, 0 if never
  evaluated). Scoring by the noise-free value is done by the caller.
- **State**: the library objects are not serialised. ``state_dict`` stores the
  seed and every told value; ``load_state_dict`` rebuilds the library and replays
  the told values, which gives the exact same state because every library is
  seeded from our seed (CMA-ES samples through our own generator).
"""

from __future__ import annotations

import importlib
import math
import warnings
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from gaitopt.names import closest
from gaitopt.optim.base import (
    BatchOptimizer,
    Recommendation,
    check_positive_int,
    check_unit_vector,
)

EXTRA = "peers"


class MissingExtraError(ImportError):
    """A peer optimiser's library is not installed."""


def _import(module: str, method: str) -> Any:
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingExtraError(
            f"method {method!r} needs the Python package {module.split('.')[0]!r}; "
            f"install the optional extra: pip install 'gaitopt[{EXTRA}]' "
            f"(or pip install -e '.[{EXTRA}]' in a checkout)"
        ) from exc


@dataclass(frozen=True)
class CMAESSettings:
    """Attributes:
    sigma0: initial step size, in units of the box.
    popsize: population size lambda; None = pycma's default 4 + 3 ln N.
    samples_per_vector: trials averaged per proposed vector.
    """

    sigma0: float = 0.2
    popsize: int | None = None
    samples_per_vector: int = 3

    def __post_init__(self) -> None:
        if not (
            isinstance(self.sigma0, int | float) and math.isfinite(self.sigma0) and self.sigma0 > 0
        ):
            raise ValueError(f"sigma0 must be a finite number > 0, got {self.sigma0!r}")
        if self.popsize is not None:
            check_positive_int(self.popsize, "popsize")
        check_positive_int(self.samples_per_vector, "samples_per_vector")


@dataclass(frozen=True)
class OptunaSettings:
    """Attributes:
    samples_per_vector: trials averaged per proposed vector.
    batch: Optuna trials asked at once (1 = fully sequential).
    n_startup_trials: random trials before the model is used (Optuna's default 10).
    """

    samples_per_vector: int = 3
    batch: int = 1
    n_startup_trials: int = 10

    def __post_init__(self) -> None:
        check_positive_int(self.samples_per_vector, "samples_per_vector")
        check_positive_int(self.batch, "batch")
        check_positive_int(self.n_startup_trials, "n_startup_trials")


@dataclass(frozen=True)
class NevergradSettings:
    """Attributes:
    optimizer: a name from ``nevergrad.optimizers.registry`` (NGOpt picks one from
        budget, dimension and the declared noise).
    samples_per_vector: trials averaged per proposed vector.
    num_workers: candidates asked at once.
    """

    optimizer: str = "NGOpt"
    samples_per_vector: int = 3
    num_workers: int = 1

    def __post_init__(self) -> None:
        if not isinstance(self.optimizer, str) or not self.optimizer:
            raise ValueError(
                f"optimizer must be a nevergrad optimizer name, got {self.optimizer!r}"
            )
        check_positive_int(self.samples_per_vector, "samples_per_vector")
        check_positive_int(self.num_workers, "num_workers")


class PeerOptimizer(BatchOptimizer):
    """Shared part of the adapters: batches of proposals, means, replayed state."""

    kind = "peer"

    def __init__(
        self,
        n_dims: int,
        *,
        budget: int,
        seed: int,
        x0: np.ndarray | None,
        settings: Any,
    ) -> None:
        super().__init__(n_dims, seed=seed)
        self.seed = int(seed)
        self.budget = check_positive_int(budget, "budget")
        self.x0 = check_unit_vector(x0, self.n_dims)
        self.settings = settings
        self.min_recommend_samples = settings.samples_per_vector
        self._proposals: list[Any] = []  # library handles of the current batch
        self._sums = np.zeros(0)
        self._counts = np.zeros(0, dtype=int)
        self._log: list[list[Any]] = []  # [request_id, value] of every tell
        self._build()

    # -- to implement --------------------------------------------------------------

    def _build(self) -> None:
        """Create the library object from ``self.seed``, ``self.x0``, ``self.settings``."""
        raise NotImplementedError

    def _propose(self) -> list[tuple[Any, np.ndarray]]:
        """Ask the library for a batch: (handle, x of shape (N,)) pairs."""
        raise NotImplementedError

    def _inform(self, handles: list[Any], means: np.ndarray) -> None:
        """Tell the library the mean fitness (maximised) of each proposal."""
        raise NotImplementedError

    def _library_recommendation(self) -> np.ndarray | None:
        raise NotImplementedError

    # -- the state machine -----------------------------------------------------------

    def _advance(self) -> None:
        if self._proposals:
            self._inform(self._proposals, self._sums / self._counts)
        proposals = self._propose()
        self._proposals = [h for h, _ in proposals]
        self._sums = np.zeros(len(proposals))
        self._counts = np.zeros(len(proposals), dtype=int)
        for k, (_, x) in enumerate(proposals):
            self._want(np.clip(x, 0.0, 1.0), k, self.settings.samples_per_vector)

    def _record(self, key: Any, value: float) -> None:
        self._sums[int(key)] += value
        self._counts[int(key)] += 1

    def tell(self, request_id: int, value: float) -> None:
        super().tell(request_id, value)
        self._log.append([int(request_id), float(value)])

    def recommend(self) -> Recommendation:
        """The library's recommendation, with our mean and count of its trials."""
        x = self._library_recommendation()
        if x is None:
            return super().recommend()
        x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
        mean, n = self.archive.stats(x)
        return Recommendation(x, mean, n)

    def _fallback_x(self) -> np.ndarray:
        return self.x0.copy() if self.x0 is not None else np.full(self.n_dims, 0.5)

    # -- state by replay -------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        return {
            "type": self.kind,
            "n_dims": self.n_dims,
            "seed": self.seed,
            "budget": self.budget,
            "x0": None if self.x0 is None else self.x0.tolist(),
            "settings": asdict(self.settings),
            "told": [list(t) for t in self._log],
            "pending_ids": sorted(self._pending),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("type") != self.kind:
            raise ValueError(f"state is of type {state.get('type')!r}, expected {self.kind!r}")
        settings = type(self.settings)(**state["settings"])
        x0 = None if state["x0"] is None else np.asarray(state["x0"], dtype=float)
        self.__init__(
            int(state["n_dims"]),
            budget=int(state["budget"]),
            seed=int(state["seed"]),
            x0=x0,
            settings=settings,
        )
        told = {int(rid): float(v) for rid, v in state["told"]}
        # Replay: ask one trial at a time in id order and tell its recorded value.
        # Requests are numbered in queue order, so the ids come out the same.
        for rid in sorted(told):
            (request,) = self.ask(1)
            if request.id != rid:
                raise ValueError(f"replay diverged: expected request {rid}, got {request.id}")
            self.tell(rid, told[rid])
        if state["pending_ids"]:
            self.ask(len(state["pending_ids"]))


class CMAES(PeerOptimizer):
    """pycma's CMA-ES on [0, 1]^N (bounds handled by pycma's BoundTransform)."""

    kind = "cmaes"

    def _build(self) -> None:
        cma = _import("cma", "cmaes")
        rng = self.rng
        opts: dict[str, Any] = {
            "bounds": [0.0, 1.0],
            "seed": None,  # never touch numpy's global state: sample through our generator
            "randn": lambda *shape: rng.standard_normal(shape),
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
            "maxfevals": math.inf,
        }
        if self.settings.popsize is not None:
            opts["popsize"] = self.settings.popsize
        x0 = self.x0 if self.x0 is not None else np.full(self.n_dims, 0.5)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self._es = cma.CMAEvolutionStrategy(x0.tolist(), self.settings.sigma0, opts)

    def _propose(self) -> list[tuple[Any, np.ndarray]]:
        xs = self._es.ask()
        return [(np.asarray(x, dtype=float), np.asarray(x, dtype=float)) for x in xs]

    def _inform(self, handles: list[Any], means: np.ndarray) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self._es.tell(handles, (-means).tolist())  # pycma minimises

    def _library_recommendation(self) -> np.ndarray | None:
        if not self._proposals:
            return None
        return np.asarray(self._es.result.xfavorite, dtype=float)


class _Optuna(PeerOptimizer):
    """Optuna study in memory, maximising; one Optuna trial per proposed vector."""

    def _sampler(self, optuna: Any) -> Any:
        """The seeded sampler (Optuna takes seeds below 2**32; ours are 64-bit)."""
        raise NotImplementedError

    def _build(self) -> None:
        optuna = _import("optuna", self.kind)
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        self._optuna = optuna
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sampler = self._sampler(optuna)
        self._study = optuna.create_study(direction="maximize", sampler=sampler)
        if self.x0 is not None:
            self._study.enqueue_trial({f"x{j}": float(v) for j, v in enumerate(self.x0)})
        self._dists = {
            f"x{j}": optuna.distributions.FloatDistribution(0.0, 1.0) for j in range(self.n_dims)
        }

    def _propose(self) -> list[tuple[Any, np.ndarray]]:
        out = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for _ in range(self.settings.batch):
                trial = self._study.ask(self._dists)
                x = np.array([trial.params[f"x{j}"] for j in range(self.n_dims)], dtype=float)
                out.append((trial, x))
        return out

    def _inform(self, handles: list[Any], means: np.ndarray) -> None:
        for trial, mean in zip(handles, means, strict=True):
            self._study.tell(trial, float(mean))

    def _library_recommendation(self) -> np.ndarray | None:
        try:
            best = self._study.best_trial
        except ValueError:  # no trial finished yet
            return None
        return np.array([best.params[f"x{j}"] for j in range(self.n_dims)], dtype=float)


class OptunaTPE(_Optuna):
    """Optuna's TPE sampler (multivariate), seeded."""

    kind = "optuna-tpe"

    def _sampler(self, optuna: Any) -> Any:
        return optuna.samplers.TPESampler(
            seed=self.seed % 2**32,
            multivariate=True,
            n_startup_trials=self.settings.n_startup_trials,
        )


class OptunaGP(_Optuna):
    """Optuna's Gaussian-process sampler (needs torch), seeded, noisy objective."""

    kind = "optuna-gp"

    def _sampler(self, optuna: Any) -> Any:
        _import("torch", self.kind)
        return optuna.samplers.GPSampler(
            seed=self.seed % 2**32,
            n_startup_trials=self.settings.n_startup_trials,
            deterministic_objective=False,
        )


class Nevergrad(PeerOptimizer):
    """A Nevergrad optimiser (NGOpt by default) told that the objective is noisy."""

    kind = "nevergrad"

    def _build(self) -> None:
        ng = _import("nevergrad", "nevergrad")
        if self.settings.optimizer not in ng.optimizers.registry:
            known = ", ".join(sorted(ng.optimizers.registry))[:300]
            near = closest(self.settings.optimizer, ng.optimizers.registry)
            hint = f" (did you mean {near!r}?)" if near else ""
            raise ValueError(
                f"unknown nevergrad optimizer {self.settings.optimizer!r}{hint}; "
                f"known: {known}, ..."
            )
        init = self.x0 if self.x0 is not None else np.full(self.n_dims, 0.5)
        param = ng.p.Array(init=init.copy(), lower=0.0, upper=1.0)
        param.random_state = np.random.RandomState(self.seed % 2**32)
        param.function.deterministic = False
        budget = max(1, self.budget // self.settings.samples_per_vector)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self._opt = ng.optimizers.registry[self.settings.optimizer](
                parametrization=param, budget=budget, num_workers=self.settings.num_workers
            )

    def _propose(self) -> list[tuple[Any, np.ndarray]]:
        out = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for _ in range(self.settings.num_workers):
                cand = self._opt.ask()
                out.append((cand, np.asarray(cand.value, dtype=float)))
        return out

    def _inform(self, handles: list[Any], means: np.ndarray) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for cand, mean in zip(handles, means, strict=True):
                self._opt.tell(cand, -float(mean))  # nevergrad minimises

    def _library_recommendation(self) -> np.ndarray | None:
        if not self._proposals:
            return None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return np.asarray(self._opt.provide_recommendation().value, dtype=float)
