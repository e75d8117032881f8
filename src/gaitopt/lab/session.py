"""An optimisation run on a robot: the operator's steps on top of the experiment store.

A lab run is one episode of a configuration (``real-robot`` by default: the starred
parameters, d_exp = 3 m, PGRL 2 from the hand-tuned gait) whose trials come from a
person or a driver instead of the simulator. Its state is the database file and
nothing else:

- the run's configuration is the store's ``runs`` row (its identity, plus a ``lab``
  entry with the heading, which also keeps ``gaitopt experiment`` from adding
  simulated trials to it);
- the optimiser is rebuilt on every step from its seed and told the stored trials in
  order (replay, as the experiment engine resumes), so the pending request is a pure
  function of the stored trials;
- the request handed out is committed (``lab_issued``) before its file is written;
  a result is committed before the next request can be computed.

So any step may be interrupted at any moment (``kill -9``, a power cut), and any
machine with the file carries on: ``next`` hands out the same pending request
again, a trial that was recorded is never asked for again, and a record is refused
unless it answers the pending, issued request.

Trials are numbered from 1 for people (``trial``); the store's ``trial_index`` is
``trial - 1``.

A configuration may declare its own parameters (``[[configuration.parameter]]``,
:mod:`gaitopt.space`): the run then asks for those, by name, in their ranges, for
the team's own walk engine; the declaration is part of the run's identity.

The module is longer than most because it is one concept, the session: its steps
(start, next, record, discard, void, status) share the replay that rebuilds the
optimiser from the stored trials, and none is meaningful without it. What they
store is the journal's (:mod:`gaitopt.lab.journal`), what they check of a result
the measurement's (:mod:`gaitopt.lab.measurement`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitopt import params as gait_params
from gaitopt.experiments import seeds
from gaitopt.experiments.config import (
    LAB_KEY,
    RESOLVED_KEY,
    SIM_ONLY_KEYS,
    ConfigError,
    Configuration,
    from_identity,
    upgrade_identity,
)
from gaitopt.experiments.engine import (
    ReplayError,
    registry_optimizer,
    resolved_settings,
    same_request,
)
from gaitopt.experiments.objectives import base_gait
from gaitopt.experiments.protocol import top_individuals
from gaitopt.experiments.records import TrialRecord
from gaitopt.experiments.schema import SEARCH
from gaitopt.experiments.store import Store, identity_differences
from gaitopt.lab import journal
from gaitopt.lab.measurement import (
    Measurement,
    RecordError,
    TrackedTrial,
    TrialResult,
    check_against_run,
    from_projection,
    outcome,
)
from gaitopt.lab.request import TrialRequest, make_request
from gaitopt.lab.track import project
from gaitopt.optim.base import Optimizer, Recommendation, Request
from gaitopt.space import ParameterSpace, Values
from gaitopt.terminal import counted

EPISODE = 0
RUN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}")


class SessionError(ValueError):
    """A step that cannot be taken now (no such run, nothing pending, ...)."""


def check_run_name(name: str) -> str:
    if not RUN_NAME.fullmatch(name):
        raise SessionError(
            f"run name {name!r}: use 1-64 letters, digits, '.', '_' or '-', "
            "starting with a letter or digit"
        )
    return name


@dataclass(frozen=True)
class LabSettings:
    """What a lab run adds to its configuration.

    Attributes:
        heading_deg: direction of the ideal straight walk in the tracker's frame,
            counter-clockwise from its +x axis (see ``gaitopt.lab.track``).
    """

    heading_deg: float = 0.0


@dataclass(frozen=True)
class Best:
    """The best single trial so far."""

    trial: int
    fitness: float
    distance_m: float | None
    time_s: float | None


@dataclass(frozen=True)
class Progress:
    """Where a run stands (``gaitopt robot status``).

    Attributes:
        fitness: the fitness of every recorded trial, in order, shape (recorded,).
        pending: the next trial (1-based), None when the run is finished.
        pending_issued: it has been handed out (``next``) and awaits its record.
        policy: the optimiser's current recommendation (its gait in physical units,
            its mean fitness and the number of trials that mean rests on).
        policy_std_error: the standard error of ``policy_mean_fitness``, for an
            optimiser that gives one (``race-cma``: its fall-aware estimate); None
            for the others, whose mean is that of the gait's own few trials.
        policy_units: the unit of each of ``policy_params``.
        stage: where the optimiser's search stands, in words (``race-cma``: searching,
            or racing to choose the recommendation); None for the others.
    """

    run: str
    configuration: str
    budget_trials: int
    recorded: int
    discarded: int
    voided: int
    pending: int | None
    pending_issued: bool
    best: Best | None
    policy_params: dict[str, float]
    policy_units: dict[str, str]
    policy_mean_fitness: float | None
    policy_samples: int
    policy_std_error: float | None
    stage: str | None
    d_exp_m: float
    heading_deg: float
    fitness: tuple[float, ...]

    @property
    def finished(self) -> bool:
        return self.pending is None

    def as_json(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        out["fitness"] = list(self.fitness)
        out["finished"] = self.finished
        return out


@dataclass
class _Replay:
    """The optimiser told every stored trial, and the request now pending.

    ``batches``: the index ranges of the batches asked so far, in order (the last
    one holds the pending trial).
    """

    optimizer: Optimizer
    records: dict[int, TrialRecord]
    pending_index: int | None
    pending: Request | None
    batches: tuple[range, ...] = ()


def _robot_identity(config: Configuration) -> dict[str, Any]:
    """The configuration's identity on a real robot, which has no simulation timestep,
    robot model or simulated world.

    ``trial.physics_steps_per_tick``, ``trial.robot`` and ``trial.world`` are left out
    (as in every robot run stored before they existed), so that changing the
    simulation's defaults never refuses a robot run.
    """
    identity = config.identity()
    for key in SIM_ONLY_KEYS:
        identity["trial"].pop(key, None)
    return identity


def _identity(config: Configuration, lab: LabSettings) -> dict[str, Any]:
    """What the store keeps and compares: the engine's run identity plus the lab's settings."""
    identity = _robot_identity(config)
    resolved = resolved_settings(config)
    if resolved is not None:  # as stored: JSON values (tuples become lists)
        identity[RESOLVED_KEY] = json.loads(json.dumps(resolved))
    return {**identity, LAB_KEY: dataclasses.asdict(lab)}


def _identity_hash(identity: dict[str, Any]) -> str:
    text = json.dumps(identity, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def configuration_from_identity(identity: dict[str, Any]) -> Configuration:
    """Rebuild the configuration a run was stored with (its ``identity``, lab entry aside).

    Raises:
        SessionError: the identity does not rebuild exactly (another gaitopt wrote it).
    """
    try:
        return from_identity(identity, robot=True)
    except ConfigError as exc:
        raise SessionError(str(exc)) from None


class Session:
    """One lab run in an open store; use :meth:`start` or :meth:`open`.

    Only one process should write at a time: the command line holds the store's
    run lock (``Store.exclusive``) around every writing step.
    """

    def __init__(self, store: Store, run: str, config: Configuration, lab: LabSettings) -> None:
        self.store = store
        self.run = run
        self.config = config
        self.lab = lab
        self.space: ParameterSpace | None = config.space
        if self.space is None:
            self.pset = gait_params.ParameterSet("searched", config.parameter_set)
            self.base = base_gait(config)

    # --- opening ---------------------------------------------------------------------------

    @classmethod
    def start(
        cls, store: Store, run: str, config: Configuration, lab: LabSettings = LabSettings()
    ) -> tuple[Session, bool]:
        """Begin run ``run``, or find it begun with the same settings.

        Returns:
            The session, and True if the run is new.

        Raises:
            SessionError: a bad name or configuration, a run of that name that is
                not a robot run, one begun with other settings, or a database that
                holds simulated runs (:meth:`check_start`). Nothing is written then.
        """
        config, identity, existing = cls.check_start(store, run, config, lab)
        journal.ensure_tables(store)
        store.register_run(run, config.name, "gaitopt robot", identity, _identity_hash(identity), 1)
        session = cls(store, run, config, lab)
        session._ensure_episode()
        return session, existing is None

    @staticmethod
    def check_start(
        store: Store, run: str, config: Configuration, lab: LabSettings = LabSettings()
    ) -> tuple[Configuration, dict[str, Any], dict[str, Any] | None]:
        """What :meth:`start` checks, reading only: call it before taking the store's
        lock, so that a refusal leaves no file behind.

        A robot run goes in a database of its own: one that holds runs of ``gaitopt
        experiment`` or ``optimize`` (a simulated study) is refused, so that the study's
        status, exports and reports never mix the robot's trials in.

        Returns:
            The configuration as the run keeps it (one episode), its identity, and the
            stored identity of a run of that name (None: the run is new).
        """
        check_startable(run, config, lab)
        existing = _run_identity(store, run)
        if existing is not None and LAB_KEY not in existing:
            raise SessionError(
                f"{store.path}: run {run!r} exists and is not a robot run (gaitopt "
                "experiment or optimize made it); choose another name"
            )
        if existing is None:
            simulated = [r.name for r in store.runs() if LAB_KEY not in r.identity]
            if simulated:
                shown_runs = ", ".join(simulated[:3]) + (", ..." if len(simulated) > 3 else "")
                own = store.path.with_name(run + ".sqlite")
                raise SessionError(
                    f"{store.path} holds {counted(len(simulated), 'simulated run')} of gaitopt "
                    f"experiment or optimize ({shown_runs}); a robot run goes in a database "
                    f"of its own: give another --db (e.g. --db {own})"
                )
        config = dataclasses.replace(
            config, protocol=dataclasses.replace(config.protocol, episodes=1)
        )
        identity = _identity(config, lab)
        if existing is not None and existing != identity:
            changed = ", ".join(identity_differences(existing, identity)) or "?"
            raise SessionError(
                f"{store.path}: run {run!r} was started with other settings (changed: "
                f"{changed}); give the same options, or start a run of another name"
            )
        return config, identity, existing

    @classmethod
    def open(cls, store: Store, run: str) -> Session:
        """The run ``run`` begun by :meth:`start`. Raises SessionError."""
        identity = _run_identity(store, run)
        if identity is None:
            known = [r.name for r in store.runs() if LAB_KEY in r.identity]
            hint = f"; robot runs here: {', '.join(known)}" if known else ""
            raise SessionError(
                f"{store.path}: no run {run!r} (begin it with gaitopt robot start {run}){hint}"
            )
        if LAB_KEY not in identity or not journal.has_tables(store):
            raise SessionError(f"{store.path}: run {run!r} is not a robot run")
        lab = LabSettings(**identity[LAB_KEY])
        config = configuration_from_identity(identity)
        if RESOLVED_KEY in identity and _identity(config, lab) != identity:
            raise SessionError(
                f"{store.path}: run {run!r}: the optimiser's preset "
                f"{config.optimizer.preset!r} has other values in this gaitopt than when "
                "the run began (changed: "
                + ", ".join(identity_differences(identity, _identity(config, lab)))
                + "); continue it with the gaitopt it began with"
            )
        return cls(store, run, config, lab)

    # --- settings ----------------------------------------------------------------------------

    @property
    def budget_trials(self) -> int:
        return self.config.budget_trials

    @property
    def d_exp_m(self) -> float:
        return self.config.trial.d_exp_m

    @property
    def v_max_mps(self) -> float:
        return self.config.trial.v_max_mps

    def gait(self, x: np.ndarray | tuple[float, ...]) -> gait_params.GaitParams | Values:
        """The physical gait of a normalised vector, clipped into [0, 1] first.

        Each value is also clamped into its range, so that rounding in the linear
        map can never put it a hair outside (the robot gets only values in range).
        With a declared space: its values by name (fixed ones too). Every value is
        rounded to :data:`SENT_DIGITS` significant digits, so that the request file
        says 0.3, not 0.30000000000000004 (the robot gets what the file says, and the
        store keeps the same; the optimiser's vector ``x`` is kept exact).
        """
        if self.space is not None:
            values = self.space.values(x)
            ranges = {p.name: (p.low, p.high) for p in self.space.parameters}
            return Values(tuple((n, _sent(v, *ranges[n])) for n, v in values.as_dict().items()))
        gait = self.pset.to_physical(np.clip(np.asarray(x, dtype=float), 0.0, 1.0), self.base)
        return gait.replace(
            **{p.name: _sent(getattr(gait, p.name), p.low, p.high) for p in self.pset.parameters}
        )

    # --- the steps ---------------------------------------------------------------------------

    def pending(self) -> TrialRequest | None:
        """The request now pending (issued or not); None when the run is finished."""
        state = self._replay()
        if state.pending_index is None:
            return None
        return self._request(state, journal.issued(self.store, self.run, state.pending_index))

    def next(self) -> TrialRequest | None:
        """Hand out the pending request, committing it first; None when finished.

        Called again before a record, it returns the same request.
        """
        state = self._replay()
        if state.pending_index is None:
            self._finish(state)
            return None
        index = state.pending_index
        issued = journal.issued(self.store, self.run, index)
        if issued is None:
            assert state.pending is not None
            x = tuple(float(v) for v in state.pending.x)
            request = self._request(state, None)  # checks the ranges before anything is stored
            issued = journal.Issued(
                index, x, request.params.as_dict(), request.seed, time.time(), request.issued_utc
            )
            journal.issue(self.store, self.run, issued)
        return self._request(state, issued)

    def record(
        self, result: TrialResult, *, trial: int | None = None, worker: str = "operator"
    ) -> TrialRecord:
        """Store the result of the pending, issued trial; refuse anything else.

        Args:
            result: a measurement or a tracked trial.
            trial: the 1-based trial this result belongs to, if the caller knows
                (a request file's ``trial``): checked against the pending one.
            worker: who measured it (the store's ``worker`` column).

        Raises:
            RecordError, TrackError: impossible values; SessionError: nothing pending,
            already recorded, another trial's result. Nothing is written then.
        """
        state = self._replay()
        index, issued = self._pending_issued(state, trial, "record")
        track = None
        if isinstance(result, TrackedTrial):
            track = result.track
            p = project(track, heading_deg=self.lab.heading_deg, d_exp_m=self.d_exp_m)
            measurement = from_projection(p, fell=result.fell)
        elif isinstance(result, Measurement):
            measurement = result
        else:
            raise RecordError(
                f"a trial's result must be a Measurement or a TrackedTrial, got {result!r}"
            )
        check_against_run(measurement, d_exp_m=self.d_exp_m, v_max_mps=self.v_max_mps)
        out = outcome(measurement, d_exp_m=self.d_exp_m, v_max_mps=self.v_max_mps)
        out["source"] = "track" if track is not None else "measurement"
        out["attempt"] = self._attempt(index)
        if track is not None:
            out["track_rows"] = track.n_rows
            out["heading_deg"] = self.lab.heading_deg
            journal.save_track(self.store, self.run, index, track, self.lab.heading_deg)
        record = TrialRecord(
            SEARCH,
            EPISODE,
            issued.x,
            issued.seed,
            out,
            max(0.0, time.time() - issued.issued_unix_s),
            worker,
            trial_index=index,
            params=issued.params,
        )
        self.store.record_trial(self.run, record)  # committed before anything else is asked
        after = self._replay()
        if after.pending_index is None:
            self._finish(after)
        return record

    def discard(self, why: str, *, trial: int | None = None) -> int:
        """Drop the pending, issued trial's attempt with a reason; it will be issued again.

        Returns the attempt number that was discarded (1 for the first).
        """
        why = " ".join(why.split())
        if not why:
            raise SessionError("say why the trial is discarded (--why TEXT)")
        state = self._replay()
        index, _ = self._pending_issued(state, trial, "discard")
        return journal.add_discard(self.store, self.run, index, why)

    def void(self, trial: int, why: str, *, and_later: bool = False) -> list[int]:
        """Take recorded trial ``trial`` (1-based) back: a record found wrong afterwards.

        The trial's row moves to the log with ``why`` (``journal.void_trials``), the
        optimiser is rebuilt by replay without it, and the same request is issued
        again. Trials of later batches were chosen after the optimiser was told the
        voided fitness, so they depend on it: they are voided with it when
        ``and_later`` is set, and refused otherwise. Trials of its own batch were
        chosen before and stay.

        Returns:
            The 1-based trials voided, in order.

        Raises:
            SessionError: an empty reason, a trial not recorded, or later trials that
                depend on it without ``and_later``. Nothing is written then.
        """
        why = " ".join(why.split())
        if not why:
            raise SessionError("say why the trial is voided (--why TEXT)")
        state = self._replay()
        index = trial - 1
        if index not in state.records:
            recorded = len(state.records)
            raise SessionError(
                f"trial {trial} is not recorded, so there is nothing to void "
                f"({recorded} trials recorded; a pending trial is discarded instead)"
            )
        batch = next(b for b in state.batches if index in b)
        later = sorted(i for i in state.records if i >= batch.stop)
        if later and not and_later:
            if len(later) == 1:
                which, depend, them = f"trial {later[0] + 1} was", "it depends", "it"
            else:
                which = f"trials {later[0] + 1}..{later[-1] + 1} were"
                depend, them = "they depend", "them"
            raise SessionError(
                f"{which} chosen after trial {trial}'s fitness was told to the optimiser, "
                f"so {depend} on it; add --and-later to void {them} too, or leave "
                f"trial {trial} as it is"
            )
        reasons = {index: why}
        reasons.update({i: f"chosen after voided trial {trial} ({why})" for i in later})
        journal.void_trials(self.store, self.run, EPISODE, reasons)
        return [i + 1 for i in sorted(reasons)]

    def progress(self) -> Progress:
        """Counts, the best trial, the optimiser's recommendation and every fitness."""
        state = self._replay()
        records = [state.records[i] for i in sorted(state.records)]
        best = None
        if records:
            top = max(records, key=lambda r: (r.fitness, -(r.trial_index or 0)))
            best = Best(
                (top.trial_index or 0) + 1,
                top.fitness,
                top.outcome.get("distance_m"),
                top.outcome.get("time_s"),
            )
        _tell_the_recorded_part_of_the_batch(state)
        rec: Recommendation = state.optimizer.recommend()
        mean = float(rec.mean_value)
        policy = self.gait(rec.x).as_dict()
        issued = state.pending_index is not None and (
            journal.issued(self.store, self.run, state.pending_index) is not None
        )
        return Progress(
            run=self.run,
            configuration=self.config.name,
            budget_trials=self.budget_trials,
            recorded=len(records),
            discarded=len(journal.discards(self.store, self.run)),
            voided=len(journal.voids(self.store, self.run)),
            pending=None if state.pending_index is None else state.pending_index + 1,
            pending_issued=issued,
            best=best,
            policy_params=policy,
            policy_units=(
                self.space.units()
                if self.space is not None
                else {p.name: p.unit for p in gait_params.PARAMETERS if p.name in policy}
            ),
            policy_mean_fitness=mean if math.isfinite(mean) else None,
            policy_samples=int(rec.n_samples),
            policy_std_error=_finite_or_none(rec.std_error),
            stage=state.optimizer.stage(),
            d_exp_m=self.d_exp_m,
            heading_deg=self.lab.heading_deg,
            fitness=tuple(r.fitness for r in records),
        )

    # --- internals ---------------------------------------------------------------------------

    def _pending_issued(
        self, state: _Replay, trial: int | None, verb: str
    ) -> tuple[int, journal.Issued]:
        """The pending trial's index and issued row, or the reason there is none."""
        if state.pending_index is None:
            raise SessionError(
                f"run {self.run!r} is finished: all {self.budget_trials} trials are recorded"
            )
        index = state.pending_index
        if trial is not None and trial != index + 1:
            if 1 <= trial <= index:
                raise SessionError(
                    f"trial {trial} is already recorded; the pending trial is {index + 1}"
                )
            raise SessionError(f"trial {trial} is not pending; the pending trial is {index + 1}")
        issued = journal.issued(self.store, self.run, index)
        if issued is None:
            last = journal.last_issued_index(self.store, self.run)
            if last is not None and last < index:
                raise SessionError(
                    f"trial {last + 1} is already recorded; nothing to {verb} until "
                    f"gaitopt robot next {self.run} issues trial {index + 1}"
                )
            raise SessionError(
                f"no trial is pending: run gaitopt robot next {self.run} first, then run "
                f"the trial it gives"
            )
        if not same_request(issued.x, state.pending.x):
            raise ReplayError(
                f"run {self.run!r}, trial {index + 1}: the optimiser now asks for another vector "
                "than the one issued (its code or settings changed since)"
            )
        return index, issued

    def _request(self, state: _Replay, issued: journal.Issued | None) -> TrialRequest:
        assert state.pending_index is not None and state.pending is not None
        index = state.pending_index
        # handed out again: the values issued, exactly (a gaitopt that rounds otherwise
        # than the one that issued it must not send another gait)
        params = self.gait(state.pending.x) if issued is None else self._issued_params(issued)
        return make_request(
            run=self.run,
            trial=index + 1,
            attempt=self._attempt(index),
            budget_trials=self.budget_trials,
            d_exp_m=self.d_exp_m,
            heading_deg=self.lab.heading_deg,
            seed=seeds.trial_seed(self.config.seed, self.config.name, EPISODE, index),
            params=params,
            searched=self.config.parameter_set,
            x=tuple(float(v) for v in state.pending.x),
            issued_utc=journal.utc_now() if issued is None else issued.issued_utc,
            space=self.space,
        )

    def _issued_params(self, issued: journal.Issued) -> gait_params.GaitParams | Values:
        """The values a stored request was issued with, as a request holds them."""
        if self.space is not None:
            return Values(tuple((n, float(issued.params[n])) for n in self.space.names))
        return gait_params.GaitParams(**{k: float(v) for k, v in issued.params.items()})

    def _attempt(self, index: int) -> int:
        """1 + how often trial ``index`` was discarded or voided."""
        return (
            1
            + journal.discard_count(self.store, self.run, index)
            + journal.void_count(self.store, self.run, index)
        )

    def _replay(self) -> _Replay:
        """Rebuild the optimiser and tell it the stored trials, batch by batch in order.

        The pending trial is the first one missing; later trials of its batch may be
        stored (a trial voided inside its batch), later batches may not.
        """
        optimizer = registry_optimizer(self.config, EPISODE)
        records = self.store.search_trials(self.run, EPISODE)
        budget = self.budget_trials
        told = 0
        batches: list[range] = []
        while told < budget:
            batch = optimizer.ask(budget - told)
            if not batch or len(batch) > budget - told:
                raise RuntimeError(
                    f"the optimiser asked for {len(batch)} trials, {budget - told} left"
                )
            batches.append(range(told, told + len(batch)))
            missing = None
            for i, request in enumerate(batch):
                index = told + i
                stored = records.get(index)
                if stored is None:
                    missing = (index, request) if missing is None else missing
                    continue
                if not same_request(stored.x, request.x):
                    raise ReplayError(
                        f"run {self.run!r}, trial {index + 1}: the optimiser now asks for "
                        "another vector than the stored trial's (its code or settings "
                        "changed since); use another --db"
                    )
            if missing is not None:
                later = [k for k in records if k >= told + len(batch)]
                if later:
                    raise ReplayError(
                        f"run {self.run!r}: trial {later[0] + 1} is stored but trial "
                        f"{missing[0] + 1} is not"
                    )
                return _Replay(optimizer, records, missing[0], missing[1], tuple(batches))
            for i, request in enumerate(batch):
                optimizer.tell(request.id, records[told + i].fitness)
            told += len(batch)
        return _Replay(optimizer, records, None, None, tuple(batches))

    def _ensure_episode(self) -> None:
        if EPISODE not in self.store.episode_status(self.run):
            self.store.set_episode(self.run, EPISODE, "running", 0)

    def _finish(self, state: _Replay) -> None:
        """Mark the episode done with its best and its K best (once; idempotent)."""
        if self.store.episode_status(self.run).get(EPISODE) == "done":
            return
        best = state.optimizer.recommend()
        mean = float(best.mean_value)
        chosen = [
            dataclasses.replace(ind, params=self.gait(ind.x).as_dict())
            for ind in top_individuals(EPISODE, state.records.values(), self.config.protocol.top_k)
        ]
        self.store.set_episode(
            self.run,
            EPISODE,
            "done",
            len(state.records),
            best_x=[float(v) for v in best.x],
            best_mean=mean if math.isfinite(mean) else None,
            best_samples=int(best.n_samples),
            individuals=chosen,
        )


def check_startable(run: str, config: Configuration, lab: LabSettings) -> None:
    """Raise SessionError unless ``config`` can be a robot run called ``run`` (checked
    before a database is opened or created)."""
    check_run_name(run)
    if config.problem is not None:
        raise SessionError(f"configuration {config.name!r} is a synthetic problem, not a robot")
    if config.is_reference:
        raise SessionError(f"configuration {config.name!r} runs no search")
    if not math.isfinite(lab.heading_deg):
        raise SessionError(f"heading must be a finite angle, got {lab.heading_deg!r}")


def _tell_the_recorded_part_of_the_batch(state: _Replay) -> None:
    """Tell the optimiser of a replay the recorded trials of the pending batch, so that
    its recommendation and stage count every recorded trial (for ``progress`` only: a
    replay that asks again must not be told them early; telling never asks)."""
    if state.pending_index is None or not state.batches:
        return
    batch = state.batches[-1]
    for index, request in zip(batch, state.optimizer.pending_requests, strict=False):
        if index in state.records:
            state.optimizer.tell(request.id, state.records[index].fitness)


SENT_DIGITS = 12
"""Significant digits of the values a request sends (far finer than any servo)."""


def _sent(value: float, low: float, high: float) -> float:
    """``value`` rounded to :data:`SENT_DIGITS` significant digits, inside [low, high]."""
    return min(max(float(f"{float(value):.{SENT_DIGITS}g}"), low), high)


def _finite_or_none(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _run_identity(store: Store, run: str) -> dict[str, Any] | None:
    row = store.connection.execute("SELECT identity FROM runs WHERE name=?", (run,)).fetchone()
    return None if row is None else upgrade_identity(json.loads(row[0]))
