"""The driver: episodes and re-evaluations of many runs, over one executor.

For every run (one configuration in the store) the engine plays the protocol:
episodes ``0..E-1`` of ``budget_trials`` trials each, then the re-evaluations of
each finished episode's K best. All episodes and re-evaluations of all runs share
one executor, so a batch of one episode and the batches of other episodes run
at the same time.

Resume is by replay: an episode's optimiser is rebuilt from its seed and told the
stored trials in order; only trials that are not stored are run. A trial is
committed before its fitness is told, and a batch is told in request order once
it is complete, so the optimiser sees the same values in the same order however
the trials were scheduled, interrupted or distributed.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt.experiments import seeds
from gaitopt.experiments.config import ConfigError, Configuration
from gaitopt.experiments.executors import Executor, TaskResult
from gaitopt.experiments.objectives import Objective, start_vector
from gaitopt.experiments.protocol import top_individuals
from gaitopt.experiments.records import Individual, TrialRecord
from gaitopt.experiments.schema import REEVAL, SEARCH
from gaitopt.experiments.store import Store
from gaitopt.numbering import shown
from gaitopt.optim.base import Optimizer, Request

OptimizerFactory = Callable[[Configuration, int], Optimizer]


class ReplayError(RuntimeError):
    """Stored trials do not match what the optimiser asks for now."""


class TrialNotStored(ReplayError):
    """A replay needs a search trial the store does not hold (yet): an episode still
    running whose batch is not all stored, or a store cut short."""


REPLAY_TOLERANCE = 1e-9
"""How far (max norm, in the unit cube) a replayed ask may lie from the stored trial.

The same code asks vectors that differ in the last bits on another CPU or with
another numpy, scipy or BLAS (their SIMD kernels round differently): the study,
resumed from its archive on another machine (an AMD EPYC with AVX2), saw Optuna
TPE's 31st ask of an episode 2.2e-16 away from the stored vector. Such an ask is the
stored trial; one farther away than 1e-9 of a parameter's range means the optimiser
changed."""


def same_request(stored_x: Sequence[float], asked_x: Sequence[float]) -> bool:
    """Whether the optimiser's ask ``asked_x`` is the stored trial's ``stored_x``.

    Both shape (N,), in [0, 1]; equal up to :data:`REPLAY_TOLERANCE` in every entry.
    """
    stored = np.asarray(stored_x, dtype=float)
    asked = np.asarray(asked_x, dtype=float)
    return stored.shape == asked.shape and bool(np.all(np.abs(stored - asked) <= REPLAY_TOLERANCE))


class TrialError(RuntimeError):
    """A trial function raised; nothing was stored for that trial.

    Attributes:
        detail: the worker's traceback.
    """

    def __init__(self, message: str, detail: str) -> None:
        super().__init__(message)
        self.detail = detail


def registry_optimizer(config: Configuration, episode: int) -> Optimizer:
    """The configuration's optimiser for ``episode``, from ``gaitopt.optim.registry``."""
    from gaitopt.optim import registry

    spec = config.optimizer
    return registry.create(
        spec.method,
        n_dims=config.n_dims,
        budget=config.budget_trials,
        seed=seeds.optimizer_seed(config.seed, config.name, episode),
        x0=start_vector(config),
        preset=spec.preset,
        **spec.settings_dict(),
    )


def resolved_settings(config: Configuration) -> dict[str, Any] | None:
    """The registry's settings for the configuration's method, preset and overrides."""
    if config.is_reference:
        return None
    from gaitopt.optim import registry
    from gaitopt.optim.base import identity_settings

    spec = config.optimizer
    settings = registry.make_settings(spec.method, spec.preset, **spec.settings_dict())
    return identity_settings(settings) if dataclasses.is_dataclass(settings) else None


def check_optimizer(config: Configuration, factory: OptimizerFactory = registry_optimizer) -> None:
    """Build episode 0's optimiser once, so a bad method or setting fails early."""
    if config.is_reference:
        return
    try:
        factory(config, 0)
    except ImportError as exc:
        raise ConfigError(f"{config.name}: optimisers are not available: {exc}") from None
    except (KeyError, TypeError, ValueError) as exc:
        msg = exc.args[0] if exc.args else exc
        raise ConfigError(f"configuration {config.name!r}: optimizer: {msg}") from None


@dataclass(frozen=True)
class RunPlan:
    """One run to play: a configuration under a name, with its trial function.

    Attributes:
        run: the name in the store (see ``config.run_name``).
        config: the configuration, overrides applied.
        source: where it came from (a file), for ``status``.
        objective: the trial function.
        search_only: play the episodes only, no re-evaluations (``gaitopt optimize``).
        resolved_settings: the optimiser's settings with its preset resolved
            (``registry.make_settings``), stored with the run so that a preset whose
            values changed in the code counts as a changed configuration.
    """

    run: str
    config: Configuration
    source: str
    objective: Objective
    search_only: bool = False
    resolved_settings: dict[str, Any] | None = None

    def identity(self) -> dict[str, Any]:
        """What the store compares: the configuration's identity and resolved settings."""
        identity = self.config.identity()
        if self.resolved_settings is not None:
            identity["resolved_optimizer_settings"] = _json_safe(self.resolved_settings)
        return identity

    def identity_hash(self) -> str:
        """The hash the store keeps of :meth:`identity` (a changed one is refused)."""
        return _hash(self.identity())

    @property
    def total_trials(self) -> int:
        p, c = self.config.protocol, self.config
        if c.is_reference:
            return 0 if self.search_only else p.episodes * p.top_k * p.reevals
        return p.episodes * c.budget_trials + (
            0 if self.search_only else p.episodes * p.top_k * p.reevals
        )


class Listener:
    """Told about progress; the command line's progress bar subclasses it."""

    def started(self, total: int, stored: int) -> None:
        """Before any trial: ``total`` trials planned, ``stored`` already done."""

    def stored_best(self, plan: RunPlan, fitness: float) -> None:
        """Before ``started``: the best search trial ``plan`` already holds (a resume)."""

    def trial(self, plan: RunPlan, record: TrialRecord) -> None:
        """One new trial was stored."""

    def episode_done(self, plan: RunPlan, episode: int) -> None:
        """An episode finished (its K best are stored)."""


class _Episode:
    """The optimiser of one episode, replayed from the store, asking new trials."""

    def __init__(
        self, plan: RunPlan, episode: int, optimizer: Optimizer, stored: dict[int, TrialRecord]
    ) -> None:
        self.plan = plan
        self.episode = episode
        self.optimizer = optimizer
        self.records = dict(stored)
        self.told = 0
        self.batch: list[tuple[int, Request]] = []
        self.waiting: set[int] = set()

    @property
    def done(self) -> bool:
        return self.told >= self.plan.config.budget_trials

    def advance(self) -> list[tuple[int, Request]]:
        """Tell what is known; return the trials (index, request) that must run now."""
        budget = self.plan.config.budget_trials
        while True:
            if self.batch:
                if self.waiting:
                    return []
                for index, request in self.batch:
                    self.optimizer.tell(request.id, self.records[index].fitness)
                self.told += len(self.batch)
                self.batch = []
            if self.told >= budget:
                return []
            requests = self.optimizer.ask(budget - self.told)
            if not requests or len(requests) > budget - self.told:
                raise RuntimeError(
                    f"optimizer {self.plan.config.optimizer.method!r} asked for "
                    f"{len(requests)} trials with {budget - self.told} left"
                )
            self.batch = [(self.told + i, r) for i, r in enumerate(requests)]
            self.waiting = set()
            for index, request in self.batch:
                stored = self.records.get(index)
                if stored is None:
                    self.waiting.add(index)
                elif not same_request(stored.x, request.x):
                    raise ReplayError(
                        f"run {self.plan.run!r}, episode {shown(self.episode)}, trial "
                        f"{shown(index)}: the "
                        "optimiser now asks for another vector than the stored trial's "
                        "(its code or settings changed since); use another --db"
                    )
            if self.waiting:
                return [(i, r) for i, r in self.batch if i in self.waiting]

    def receive(self, record: TrialRecord) -> None:
        assert record.trial_index is not None
        self.records[record.trial_index] = record
        self.waiting.discard(record.trial_index)


class Engine:
    """Plays a list of runs to the end, storing every trial.

    Args:
        store: the open database (only the engine writes to it).
        executor: where the trials run.
        plans: the runs.
        optimizer_factory: builds an episode's optimiser (the registry by default).
        listener: progress reports.
    """

    def __init__(
        self,
        store: Store,
        executor: Executor,
        plans: Sequence[RunPlan],
        *,
        optimizer_factory: OptimizerFactory = registry_optimizer,
        listener: Listener | None = None,
    ) -> None:
        self.store = store
        self.executor = executor
        self.plans = list(plans)
        self.factory = optimizer_factory
        self.listener = listener or Listener()
        self._episodes: dict[tuple[int, int], _Episode] = {}

    # --- public ---------------------------------------------------------------------------

    def register(self) -> None:
        """Record every run in the store (refusing a changed configuration)."""
        for plan in self.plans:
            self.store.register_run(
                plan.run,
                plan.config.name,
                plan.source,
                plan.identity(),
                plan.identity_hash(),
                plan.config.protocol.episodes,
                search_only=plan.search_only,
            )

    def run(self) -> None:
        """Register the runs, then run every missing trial. Raises what a trial raises."""
        self.register()
        total = sum(p.total_trials for p in self.plans)
        stored = 0
        for p_index, plan in enumerate(self.plans):
            stored += self._start_plan(p_index, plan)
        self.listener.started(total, stored)
        try:
            while self.executor.pending():
                for key, result in self.executor.wait():
                    self._receive(key, result)
        finally:
            self.executor.close()

    # --- scheduling -------------------------------------------------------------------------

    def _start_plan(self, p_index: int, plan: RunPlan) -> int:
        """Queue a run's missing work; return how many of its trials are stored."""
        config = plan.config
        status = self.store.episode_status(plan.run)
        stored = 0
        if config.is_reference:
            if not self.store.individuals(plan.run):
                x0 = start_vector(dataclasses.replace(config, start="hand-tuned"))
                assert x0 is not None
                ind = Individual(
                    0, 0, 0, tuple(float(v) for v in x0), 0.0, 0, plan.objective.physical(x0)
                )
                self.store.set_episode(plan.run, 0, "done", 0, individuals=[ind])
            if not plan.search_only:
                stored += self._queue_reevals(p_index, plan, 0)
            return stored
        best: float | None = None
        for episode in range(config.protocol.episodes):
            search = self.store.search_trials(plan.run, episode)
            stored += len(search)
            for record in search.values():
                best = record.fitness if best is None else max(best, record.fitness)
            if status.get(episode) == "done":
                if not plan.search_only:
                    stored += self._queue_reevals(p_index, plan, episode)
                continue
            if episode not in status:
                self.store.set_episode(plan.run, episode, "running", len(search))
            optimizer = self.factory(config, episode)
            ep = _Episode(plan, episode, optimizer, search)
            self._episodes[(p_index, episode)] = ep
            self._advance(p_index, ep)
        if best is not None:
            self.listener.stored_best(plan, best)
        return stored

    def _advance(self, p_index: int, ep: _Episode) -> None:
        config = ep.plan.config
        for index, request in ep.advance():
            seed = seeds.trial_seed(config.seed, config.name, ep.episode, index)
            x = tuple(float(v) for v in request.x)
            self.executor.submit((p_index, SEARCH, ep.episode, index), ep.plan.objective, x, seed)
        if ep.done:
            self._finish_episode(p_index, ep)

    def _finish_episode(self, p_index: int, ep: _Episode) -> None:
        plan, config = ep.plan, ep.plan.config
        best = ep.optimizer.recommend()
        chosen = [
            dataclasses.replace(ind, params=plan.objective.physical(ind.x))
            for ind in top_individuals(ep.episode, ep.records.values(), config.protocol.top_k)
        ]
        mean = float(best.mean_value)
        self.store.set_episode(
            plan.run,
            ep.episode,
            "done",
            len(ep.records),
            best_x=[float(v) for v in best.x],
            best_mean=mean if np.isfinite(mean) else None,
            best_samples=int(best.n_samples),
            optimizer_state=_json_safe(ep.optimizer.state_dict()),
            individuals=chosen,
        )
        del self._episodes[(p_index, ep.episode)]
        self.listener.episode_done(plan, ep.episode)
        if not plan.search_only:
            self._queue_reevals(p_index, plan, ep.episode)

    def _queue_reevals(self, p_index: int, plan: RunPlan, episode: int) -> int:
        config = plan.config
        p = config.protocol
        repetitions = p.episodes * p.top_k * p.reevals if config.is_reference else p.reevals
        done = self.store.reeval_fitness(plan.run)
        stored = 0
        for ind in self.store.individuals(plan.run, episode):
            for rep in range(repetitions):
                if (ind.individual, rep) in done:
                    stored += 1
                    continue
                seed = seeds.reeval_seed(config.seed, config.name, ind.individual, rep)
                key = (p_index, REEVAL, ind.individual, rep, episode)
                self.executor.submit(key, plan.objective, ind.x, seed)
        return stored

    def _receive(self, key: Hashable, result: TaskResult) -> None:
        assert isinstance(key, tuple)
        p_index, phase = key[0], key[1]
        plan = self.plans[p_index]
        config = plan.config
        if result.error is not None:
            where = (
                f"episode {shown(key[2])}, trial {shown(key[3])}"
                if phase == SEARCH
                else (f"individual {shown(key[2])}, re-evaluation {shown(key[3])}")
            )
            first = result.error.splitlines()[0]
            raise TrialError(
                f"run {plan.run!r}, {where} failed on {result.worker}: {first}", result.error
            )
        if phase == SEARCH:
            _, _, episode, index = key
            ep = self._episodes[(p_index, episode)]
            x = tuple(float(v) for v in dict(ep.batch)[index].x)
            record = TrialRecord(
                SEARCH,
                episode,
                x,
                seeds.trial_seed(config.seed, config.name, episode, index),
                result.outcome,
                result.duration_s,
                result.worker,
                trial_index=index,
                params=plan.objective.physical(x),
            )
            self.store.record_trial(plan.run, record)  # committed before it is told
            self.listener.trial(plan, record)
            ep.receive(record)
            self._advance(p_index, ep)
        else:
            _, _, individual, rep, episode = key
            ind = next(
                i for i in self.store.individuals(plan.run, episode) if i.individual == individual
            )
            record = TrialRecord(
                REEVAL,
                episode,
                ind.x,
                seeds.reeval_seed(config.seed, config.name, individual, rep),
                result.outcome,
                result.duration_s,
                result.worker,
                individual=individual,
                repetition=rep,
                params=ind.params,
            )
            self.store.record_trial(plan.run, record)
            self.listener.trial(plan, record)


def _hash(identity: dict[str, Any]) -> str:
    text = json.dumps(identity, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _json_safe(value: Any) -> Any:
    """numpy scalars and arrays inside a state dict -> plain JSON values."""
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value
