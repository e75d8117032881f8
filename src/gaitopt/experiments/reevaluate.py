"""Extra re-evaluations after a run: the optimiser's recommendation, and the protocol's
picks at an earlier budget (``gaitopt reevaluate``).

The protocol re-evaluates the K vectors of best mean fitness over an episode's search
trials. For an optimiser that samples each vector once these are its luckiest single
trials, not what it recommends; and a budget of n < ``budget_trials`` trials can be
read off the same runs. For every finished episode and every n of ``--at``:

- ``recommended``: the optimiser's recommendation after its first n trials. A fresh
  optimiser (from the episode's seed, as the engine builds it) is asked batch by batch
  exactly as the engine asked it (each asked vector must equal the stored one) and
  told the stored trials in request order, the first n only (of the batch that goes
  past n, the trials before n: what a run of n trials would have been told); then
  ``recommend()``. At n = budget it must equal the stored ``best_x``: the check that
  the replay is the run's.
- ``top-k``: the protocol's K best (``protocol.top_individuals``) among the episode's
  first n search trials. At n = budget these are the protocol's own individuals,
  already re-evaluated: they are read from the store, not run again.
- ``own``: the method's own output after its first n trials, as its algorithm defines
  it (``optim.base.own_recommendation``: PGRL its current policy, PSO its global best),
  rebuilt by the same replay. For the methods whose own output is their
  ``recommend()`` (race-cma, random search, the peers: ``registry.own_is_recommend``)
  it is the ``recommended`` choice itself: its re-evaluations are those rows, run
  where missing, not a second set.
- ``common``: one way of choosing applied to every method alike, on the episode's
  first n search trials only: the vector of highest shrunken mean
  (``protocol.shrunken_best``). It spends no trial of its own: the search's trials
  are all it reads.

Each chosen vector is re-evaluated R times with seeds of their own stream
(``seeds.extra_reeval_seed``), on the executors of ``gaitopt experiment``; every
trial is a row of the store's ``extra_reevals`` table, committed as it finishes, so
an interrupted command loses only the trials in flight and resumes where it stopped.
Nothing of the run itself (its trials, episodes, identity) is touched.

The module is over 600 lines because it is one concept, the re-evaluation of a
stored run: the four kinds share the replay that rebuilds the optimiser, the seeds,
the plan of what is missing and the rows it stores and reads back.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Hashable, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from gaitopt.experiments import config as cfg
from gaitopt.experiments import seeds
from gaitopt.experiments.engine import (
    Listener,
    OptimizerFactory,
    ReplayError,
    RunPlan,
    TrialError,
    TrialNotStored,
    registry_optimizer,
    resolved_settings,
    same_request,
)
from gaitopt.experiments.executors import Executor, TaskResult
from gaitopt.experiments.objectives import make_objective
from gaitopt.experiments.protocol import Summary, shrunken_best, summarize, top_individuals
from gaitopt.experiments.records import ExtraReeval, RunInfo, TrialRecord
from gaitopt.experiments.schema import counts_as_fall
from gaitopt.experiments.store import Store
from gaitopt.numbering import shown
from gaitopt.optim.base import Optimizer, own_recommendation

RECOMMENDED, TOP_K, OWN, COMMON = seeds.EXTRA_KINDS
KINDS = seeds.EXTRA_KINDS
DEFAULT_KINDS = (RECOMMENDED, TOP_K)
"""What ``gaitopt reevaluate`` re-evaluates without ``--kind``."""
REPLAYED = (RECOMMENDED, OWN)
"""The kinds chosen by replaying the optimiser (the others read the stored trials)."""
PHASE = "extra"
"""The phase of the records handed to a :class:`Listener` (neither search nor reeval)."""


class ReevaluateError(ValueError):
    """The request cannot be done as asked (unknown run, n out of range, nothing to do)."""


@dataclass(frozen=True)
class Choice:
    """A vector chosen from an episode for re-evaluation.

    Attributes:
        kind: one of :data:`KINDS`.
        at_trials: n, the search trials the chooser may use.
        episode, rank: where it comes from (rank 0 but for ``top-k``).
        x: the normalised vector, shape (N,).
        mean: the chooser's own estimate of its fitness (None: none).
        samples: the trials that estimate rests on.
        std_error: the standard error of ``mean`` (None: the chooser gives none).
    """

    kind: str
    at_trials: int
    episode: int
    rank: int
    x: tuple[float, ...]
    mean: float | None
    samples: int
    std_error: float | None = None


@dataclass(frozen=True)
class Target:
    """One run to re-evaluate: its plan (configuration and trial function), its finished
    episodes, and the notes on what is left out."""

    plan: RunPlan
    episodes: tuple[int, ...]
    notes: tuple[str, ...] = ()

    @property
    def run(self) -> str:
        return self.plan.run


# --- choosing ----------------------------------------------------------------------------


def replay(
    optimizer: Optimizer,
    trials: Mapping[int, TrialRecord],
    *,
    budget: int,
    stop: int,
    where: str,
) -> None:
    """Tell ``optimizer`` the first ``stop`` stored trials, asked as the engine asked them.

    Each batch is asked as the engine asks it (``ask(budget - told)``) and checked
    against the stored trials (the same vectors, up to the last bits:
    :func:`~gaitopt.experiments.engine.same_request`), then told in request order;
    of the batch that goes past ``stop`` only the trials before ``stop`` are told, as
    a run of ``stop`` trials would have been told them.

    Raises:
        ReplayError: the optimiser asks another vector (TrialNotStored: a trial is
            missing).
    """
    told = 0
    while told < stop:
        requests = optimizer.ask(budget - told)
        if not requests or told + len(requests) > budget:
            raise ReplayError(
                f"{where}: the optimiser asked for {len(requests)} trials with {budget - told} left"
            )
        for i, request in enumerate(requests):
            stored = trials.get(told + i)
            if stored is None:
                raise TrialNotStored(f"{where}: search trial {shown(told + i)} is not stored")
            if not same_request(stored.x, request.x):
                raise ReplayError(
                    f"{where}, trial {shown(told + i)}: the optimiser now asks for another "
                    "vector than the stored trial's (its code or settings changed since the "
                    "run); its recommendations cannot be rebuilt"
                )
        for i, request in enumerate(requests[: stop - told]):
            optimizer.tell(request.id, trials[told + i].fitness)
        told += min(len(requests), stop - told)


def recommendations(
    config: cfg.Configuration,
    episode: int,
    trials: Mapping[int, TrialRecord],
    best_x: Sequence[float] | None,
    at: Sequence[int],
    *,
    factory: OptimizerFactory = registry_optimizer,
    where: str = "",
    kind: str = RECOMMENDED,
    whole: bool = True,
) -> dict[int, Choice]:
    """The recommendation (``kind`` ``recommended``) or the method's own output
    (``own``) after each n of ``at`` trials of one finished episode.

    For each n a fresh optimiser of the episode (its seed, as the engine builds it) is
    told the first n stored trials (:func:`replay`) and asked ``recommend()`` (or
    :func:`~gaitopt.optim.base.own_recommendation`). The whole episode is replayed too
    (``whole``; False for an episode still running): its recommendation must be the
    stored ``best_x``, the check that the replay is the run's (the replay checks every
    vector the optimiser asks against the stored trial's in any case).

    Raises:
        ReplayError: the replay differs from the stored run.
    """
    if kind not in REPLAYED:
        raise ValueError(f"kind must be one of {REPLAYED}, got {kind!r}")
    budget = config.budget_trials
    where = where or f"episode {shown(episode)}"
    out: dict[int, Choice] = {}
    for n in sorted({*at, budget} if whole else set(at)):
        optimizer = factory(config, episode)
        replay(optimizer, trials, budget=budget, stop=n, where=where)
        rec = optimizer.recommend()
        if n == budget and (best_x is None or not same_request(best_x, rec.x)):
            raise ReplayError(
                f"{where}: the replayed optimiser recommends another vector than the "
                "stored best_x (its code changed since the run); nothing stored"
            )
        if kind == OWN:
            rec = own_recommendation(optimizer)
        x = tuple(float(v) for v in rec.x)
        mean, std_error = float(rec.mean_value), float(rec.std_error)
        out[n] = Choice(
            kind,
            n,
            episode,
            0,
            x,
            mean if math.isfinite(mean) else None,
            int(rec.n_samples),
            std_error if math.isfinite(std_error) else None,
        )
    return {n: out[n] for n in at}


def top_choices(
    episode: int, trials: Mapping[int, TrialRecord], n: int, top_k: int
) -> list[Choice]:
    """The protocol's K best among the first ``n`` search trials of an episode."""
    first = [t for i, t in trials.items() if i < n]
    return [
        Choice(TOP_K, n, episode, ind.rank, ind.x, ind.episode_mean, ind.episode_samples)
        for ind in top_individuals(episode, first, top_k)
    ]


def common_choice(episode: int, trials: Mapping[int, TrialRecord], n: int) -> Choice | None:
    """The common rule's pick among the first ``n`` search trials of an episode
    (:func:`~gaitopt.experiments.protocol.shrunken_best`), with its shrunken mean as the
    chooser's estimate; None without trials."""
    picked = shrunken_best(t for i, t in trials.items() if i < n)
    if picked is None:
        return None
    c = picked.candidate
    return Choice(COMMON, n, episode, 0, c.x, picked.shrunken_mean, c.n_samples)


def stored_kind(method: str, kind: str) -> str:
    """The kind whose rows hold ``kind`` for a run of ``method``: ``recommended`` for
    ``own`` where the method's own output is its ``recommend()``, else ``kind``."""
    from gaitopt.optim import registry

    if kind == OWN and registry.own_is_recommend(method):
        return RECOMMENDED
    return kind


def check_kinds(kinds: Sequence[str] | None) -> tuple[str, ...]:
    """``kinds`` in the order of :data:`KINDS`, each once (default: :data:`DEFAULT_KINDS`).

    Raises:
        ReevaluateError: an unknown kind.
    """
    if not kinds:
        return DEFAULT_KINDS
    for kind in kinds:
        if kind not in KINDS:
            raise ReevaluateError(f"--kind {kind!r}: give one of {', '.join(KINDS)}")
    return tuple(k for k in KINDS if k in kinds)


# --- what to run -------------------------------------------------------------------------


def target(store: Store, info: RunInfo) -> Target | None:
    """The run ``info`` as a target, or None (with the reason) for runs that are left out:
    hand-tuned references (no search) and robot runs.

    Raises:
        cfg.ConfigError: the run cannot be rebuilt by this gaitopt.
        StoreError: its configuration, with the optimiser's presets resolved by this
            gaitopt, differs from the stored one.
    """
    ident = info.identity
    if ident.get("optimizer", {}).get("method") == cfg.REFERENCE_METHOD:
        return None
    if cfg.LAB_KEY in ident:
        return None
    try:
        config = cfg.from_identity(ident, episodes=max(1, info.episodes_planned))
    except cfg.ConfigError as exc:
        raise cfg.ConfigError(f"run {info.name!r}: {exc}") from None
    objective = make_objective(config)
    objective.check()
    plan = RunPlan(info.name, config, info.source, objective)
    plan = dataclasses.replace(plan, resolved_settings=resolved_settings(config))
    store.check_run(info.name, plan.identity(), plan.identity_hash())
    status = store.episode_status(info.name)
    done = tuple(sorted(e for e, s in status.items() if s == "done"))
    notes = tuple(
        f"run {info.name!r}: episode {shown(e)} is not finished; left out"
        for e in range(info.episodes_planned)
        if status.get(e) != "done"
    )
    return Target(plan, done, notes)


def left_out(info: RunInfo) -> str:
    """Why :func:`target` leaves the run out."""
    if cfg.LAB_KEY in info.identity:
        return f"run {info.name!r} is a real robot's; left out"
    return f"run {info.name!r} is a hand-tuned reference (no search); left out"


def check_at(
    targets: Sequence[Target], at: Sequence[int] | None, *, notes: list[str] | None = None
) -> dict[str, tuple[int, ...]]:
    """The n of every run: ``at`` (default: the run's budget), each in [1, budget].

    ``notes``: for a group whose runs have different budgets. Where given, an n above a
    run's budget is left out for that run with a note appended (a run left with no n
    is left out entirely); where None, it is refused.

    Raises:
        ReevaluateError: an n below 1, an n above a run's budget (without ``notes``),
            or no run left with any n.
    """
    out = {}
    for t in targets:
        budget = t.plan.config.budget_trials
        wanted = tuple(sorted(set(at))) if at else (budget,)
        for n in wanted:
            if n < 1 or (n > budget and notes is None):
                raise ReevaluateError(
                    f"--at {n}: run {t.run!r} has {budget} trials per episode; "
                    f"give n in [1, {budget}]"
                )
        kept = tuple(n for n in wanted if n <= budget)
        if notes is not None and kept != wanted:
            beyond = ", ".join(str(n) for n in wanted if n > budget)
            what = "left out for it" if kept else "so the run is left out"
            notes.append(f"run {t.run!r} has {budget} trials per episode: --at {beyond} {what}")
        if kept:
            out[t.run] = kept
    if not out:
        raise ReevaluateError(f"--at {', '.join(map(str, at or ()))}: above every run's budget")
    return out


def choices(
    store: Store,
    t: Target,
    at: Sequence[int],
    *,
    factory: OptimizerFactory = registry_optimizer,
    skip: set[tuple[str, int, int]] | None = None,
    kinds: Sequence[str] = DEFAULT_KINDS,
    whole: bool = True,
) -> list[Choice]:
    """Every vector of ``t`` to re-evaluate for the n of ``at`` and each of ``kinds``:
    the recommendations, the K best for n < budget (the protocol's own at the budget
    are not run again), the own outputs (``recommended`` choices where they are the
    method's own: :func:`stored_kind`) and the common rule's picks.

    ``skip``: (kind, n, episode) whose re-evaluations are all stored; not chosen again.
    ``whole``: replay each whole episode as a check (:func:`recommendations`); False for
    episodes still running.
    """
    config, skip = t.plan.config, skip or set()
    budget, top_k = config.budget_trials, config.protocol.top_k
    method = config.optimizer.method
    kinds = list(dict.fromkeys(stored_kind(method, k) for k in kinds))
    out: list[Choice] = []
    for episode in t.episodes:
        want = {
            kind: [
                n for n in at if (kind, n, episode) not in skip and (kind != TOP_K or n < budget)
            ]
            for kind in kinds
        }
        if not any(want.values()):
            continue
        trials = store.search_trials(t.run, episode)
        best = store.episode_best(t.run, episode) if any(want.get(k) for k in REPLAYED) else None
        for kind in kinds:
            if not want[kind]:
                continue
            if kind in REPLAYED:
                found = recommendations(
                    config,
                    episode,
                    trials,
                    None if best is None else best[0],
                    want[kind],
                    factory=factory,
                    where=f"run {t.run!r}, episode {shown(episode)}",
                    kind=kind,
                    whole=whole,
                )
                out += [found[n] for n in want[kind]]
            elif kind == TOP_K:
                for n in want[kind]:
                    out += top_choices(episode, trials, n, top_k)
            else:
                out += [c for n in want[kind] if (c := common_choice(episode, trials, n))]
    return out


def _recommended_done(
    stored: set[tuple[str, int, int, int, int]], reevals: int
) -> set[tuple[str, int, int]]:
    """(kind, n, episode) of the one-vector kinds (``recommended``, ``own``,
    ``common``) whose R re-evaluations are all stored: their optimiser need not be
    replayed again, nor their trials read. (The K best are cheap to choose again.)"""
    counts: dict[tuple[str, int, int], int] = {}
    for kind, n, episode, _rank, rep in stored:
        if kind != TOP_K and rep < reevals:
            counts[(kind, n, episode)] = counts.get((kind, n, episode), 0) + 1
    return {group for group, count in counts.items() if count >= reevals}


# --- running -----------------------------------------------------------------------------


def plan(
    store: Store,
    targets: Sequence[Target],
    at: Mapping[str, Sequence[int]],
    *,
    reevals: int | None = None,
    factory: OptimizerFactory = registry_optimizer,
    kinds: Sequence[str] = DEFAULT_KINDS,
) -> list[tuple[int, Choice]]:
    """Every vector of ``kinds`` to re-evaluate, (target index, choice), chosen on
    ``store`` (which may be opened read-only): all of them but the one-vector choices
    whose R re-evaluations are all stored, whose optimiser is not replayed again.

    Raises:
        ReplayError: an episode's replay differs from the stored run.
    """
    out = []
    for i, t in enumerate(targets):
        stored = {r.key for r in store.extra_reevals(t.run)}
        done = _recommended_done(stored, reevals or t.plan.config.protocol.reevals)
        found = choices(store, t, at[t.run], factory=factory, skip=done, kinds=kinds)
        out += [(i, c) for c in found]
    return out


def trial_seconds(store: Store, run: str) -> float:
    """What one re-evaluation of ``run`` will take, in seconds of one worker: the mean
    wall time of its extra re-evaluations so far, else of its protocol's (walks of its
    best gaits, as these are), else of its search trials; 0 without any."""
    extra = store.extra_reevals(run)
    if extra:
        return sum(r.duration_s for r in extra) / len(extra)
    for phase in ("reeval", "search"):
        seconds = store.mean_duration_s(run, phase)
        if seconds is not None:
            return seconds
    return 0.0


def missing_trials(
    store: Store, info: RunInfo, kind: str, at: Sequence[int], reevals: int | None = None
) -> int:
    """How many trials ``gaitopt reevaluate --kind KIND --at ...`` would run for the run
    ``info``, counted from the stored rows without choosing anything (no replay): R per
    finished episode and n at most the budget (K*R for ``top-k`` below the budget, none
    at it), less those stored. 0 for runs :func:`target` leaves out."""
    ident = info.identity
    method = ident.get("optimizer", {}).get("method")
    budget = int(ident.get("budget_trials") or 0)
    if method == cfg.REFERENCE_METHOD or cfg.LAB_KEY in ident or not budget:
        return 0
    protocol = ident.get("protocol", {})
    r = int(reevals or protocol.get("reevals", 1))
    k = int(protocol.get("top_k", 1)) if kind == TOP_K else 1
    kind = stored_kind(str(method), kind)
    status = store.episode_status(info.name)
    done = [e for e in range(info.episodes_planned) if status.get(e) == "done"]
    stored = {row.key for row in store.extra_reevals(info.name, kind)}
    count = 0
    for n in at:
        if n > budget or (kind == TOP_K and n == budget):
            continue
        for episode in done:
            count += sum(
                (kind, n, episode, rank, rep) not in stored for rank in range(k) for rep in range(r)
            )
    return count


class Reevaluator:
    """Runs the missing re-evaluations of the planned choices, storing each as it finishes.

    Args:
        store: the open database (writable; the caller holds its run lock).
        executor: where the trials run.
        targets: the runs.
        at: the n of each run (:func:`check_at`), for the count of stored trials.
        planned: the choices (:func:`plan`).
        reevals: R (default: each run's protocol R).
        listener: progress reports (``started``, ``trial``).
        window: tasks handed to the executor ahead of the results, per worker.
        kinds: the kinds asked for, for the count of stored trials (default: all).
    """

    def __init__(
        self,
        store: Store,
        executor: Executor,
        targets: Sequence[Target],
        at: Mapping[str, Sequence[int]],
        planned: Sequence[tuple[int, Choice]],
        *,
        reevals: int | None = None,
        listener: Listener | None = None,
        window: int = 4,
        kinds: Sequence[str] = KINDS,
    ) -> None:
        self.kinds = tuple(kinds)
        self.store = store
        self.executor = executor
        self.targets = list(targets)
        self.at = at
        self.planned = list(planned)
        self.reevals = reevals
        self.listener = listener or Listener()
        self.window = max(1, window * max(1, getattr(executor, "workers", 1)))
        self._choices: dict[Hashable, Choice] = {}

    def repetitions(self, t: Target) -> int:
        return self.reevals or t.plan.config.protocol.reevals

    def tasks(self) -> tuple[list[tuple[int, Choice, int]], int]:
        """The trials not stored, and how many are (:func:`tasks`)."""
        return tasks(
            self.store, self.targets, self.at, self.planned, reevals=self.reevals, kinds=self.kinds
        )

    def run(self) -> int:
        """Run every missing trial; returns how many were run. Raises what a trial raises."""
        todo, stored = self.tasks()
        self.listener.started(stored + len(todo), stored)
        try:
            if todo:
                self.store.ensure_extra_reevals()
            queue: Iterator[tuple[int, Choice, int]] = iter(todo)
            self._fill(queue)
            while self.executor.pending():
                for key, result in self.executor.wait():
                    self._receive(key, result)
                self._fill(queue)
        finally:
            self.executor.close()
        return len(todo)

    def _fill(self, queue: Iterator[tuple[int, Choice, int]]) -> None:
        while self.executor.pending() < self.window:
            item = next(queue, None)
            if item is None:
                return
            i, choice, rep = item
            config = self.targets[i].plan.config
            key = (i, choice.kind, choice.at_trials, choice.episode, choice.rank, rep)
            self._choices[key] = choice
            seed = _seed(config, choice, rep)
            self.executor.submit(key, self.targets[i].plan.objective, choice.x, seed)

    def _receive(self, key: Hashable, result: TaskResult) -> None:
        assert isinstance(key, tuple)
        i, rep = key[0], key[-1]
        plan = self.targets[i].plan
        choice = self._choices.pop(key)
        if result.error is not None:
            first = result.error.splitlines()[0]
            raise TrialError(
                f"run {plan.run!r}, {choice.kind} after {choice.at_trials} trials, episode "
                f"{shown(choice.episode)}, rank {shown(choice.rank)}, repetition {shown(rep)} "
                f"failed on {result.worker}: {first}",
                result.error,
            )
        seed = _seed(plan.config, choice, rep)
        row = ExtraReeval(
            choice.kind,
            choice.at_trials,
            choice.episode,
            choice.rank,
            rep,
            choice.x,
            seed,
            result.outcome,
            choice.mean,
            choice.samples,
            plan.objective.physical(choice.x),
            result.duration_s,
            result.worker,
        )
        self.store.record_extra_reeval(plan.run, row)
        record = TrialRecord(
            PHASE, choice.episode, choice.x, seed, result.outcome, result.duration_s, result.worker
        )
        self.listener.trial(plan, record)


def tasks(
    store: Store,
    targets: Sequence[Target],
    at: Mapping[str, Sequence[int]],
    planned: Sequence[tuple[int, Choice]],
    *,
    reevals: int | None = None,
    kinds: Sequence[str] = KINDS,
) -> tuple[list[tuple[int, Choice, int]], int]:
    """The trials of ``planned`` not stored, (target index, choice, repetition), and how
    many of the runs' re-evaluations of ``kinds`` at their n are stored."""

    def repetitions(t: Target) -> int:
        return reevals or t.plan.config.protocol.reevals

    stored = {i: {r.key for r in store.extra_reevals(t.run)} for i, t in enumerate(targets)}
    todo = [
        (i, c, rep)
        for i, c in planned
        for rep in range(repetitions(targets[i]))
        if (c.kind, c.at_trials, c.episode, c.rank, rep) not in stored[i]
    ]
    wanted = [{stored_kind(t.plan.config.optimizer.method, k) for k in kinds} for t in targets]
    count = sum(
        1
        for i, t in enumerate(targets)
        for k in stored[i]
        if k[0] in wanted[i] and k[1] in at[t.run] and k[4] < repetitions(t)
    )
    return todo, count


def _seed(config: cfg.Configuration, choice: Choice, rep: int) -> int:
    return seeds.extra_reeval_seed(
        config.seed, config.name, choice.kind, choice.at_trials, choice.episode, choice.rank, rep
    )


# --- reading -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Reevaluated:
    """One re-evaluation of a chosen vector: where it came from and its fitness."""

    episode: int
    rank: int
    repetition: int
    x: tuple[float, ...]
    fitness: float
    fell: bool = False
    """The robot fell (or the simulation became unstable) in this trial."""
    chosen_mean: float | None = None
    """The chooser's own estimate of the vector's fitness (:attr:`Choice.mean`)."""


def reevaluated(store: Store, run: str, kind: str, at_trials: int) -> list[Reevaluated]:
    """The re-evaluations of ``kind`` after ``at_trials`` trials of ``run``, by episode,
    rank and repetition: the protocol's own for top-k at the run's budget, the
    ``extra_reevals`` table's otherwise (for ``own``, the ``recommended`` rows where the
    method's own output is its recommendation: :func:`stored_kind`)."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    identity = store.run_identity(run)
    if identity is None:
        raise ValueError(f"no run called {run!r}")
    kind = stored_kind(str(identity.get("optimizer", {}).get("method")), kind)
    if kind == TOP_K and at_trials == identity.get("budget_trials"):
        fitness = store.reeval_fitness(run)
        falls = store.reeval_falls(run)
        found = [
            Reevaluated(
                ind.episode, ind.rank, rep, ind.x, f, (individual, rep) in falls, ind.episode_mean
            )
            for ind in store.individuals(run)
            for (individual, rep), f in fitness.items()
            if individual == ind.individual
        ]
        return sorted(found, key=lambda r: (r.episode, r.rank, r.repetition))
    return [
        Reevaluated(
            r.episode,
            r.rank,
            r.repetition,
            r.x,
            r.fitness,
            counts_as_fall(r.outcome.get("fell"), r.outcome.get("reason")),
            r.chosen_mean,
        )
        for r in store.extra_reevals(run, kind, at_trials)
    ]


@dataclass(frozen=True)
class Row:
    """One line of the closing table: a run's re-evaluations of one kind at one n."""

    run: str
    kind: str
    at_trials: int
    episodes: int
    summary: Summary | None
    mean: float | None = None
    """The mean of the re-evaluations (every fall counted; None without any)."""
    falls: int = 0
    """Re-evaluations in which the robot fell, of ``summary.n``."""

    def as_dict(self) -> dict[str, object]:
        return {
            "run": self.run,
            "kind": self.kind,
            "at_trials": self.at_trials,
            "episodes": self.episodes,
            "summary": None if self.summary is None else self.summary.as_dict(),
            "mean": self.mean,
            "falls": self.falls,
        }


def rows(
    store: Store,
    targets: Sequence[Target],
    at: Mapping[str, Sequence[int]],
    kinds: Sequence[str] = DEFAULT_KINDS,
) -> list[Row]:
    """Per run, kind of ``kinds`` and n: episodes with values, the values' summary, mean
    and falls."""
    out = []
    for t in targets:
        for kind in kinds:
            for n in at[t.run]:
                values = reevaluated(store, t.run, kind, n)
                episodes = len({v.episode for v in values})
                fitness = [v.fitness for v in values]
                mean = float(np.mean(fitness)) if fitness else None
                falls = sum(v.fell for v in values)
                out.append(Row(t.run, kind, n, episodes, summarize(fitness), mean, falls))
    return out
