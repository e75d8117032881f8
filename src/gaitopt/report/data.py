"""What the report draws, read from the experiment store: runs grouped into experiments.

An *experiment* is every run whose configuration came from one TOML file (its
``source``): ``fig2``, ``fig3``, ``params``, ``real`` or a user's own file. Runs are
ordered as the file lists them (the paper's order) and labelled as the paper does
(:mod:`gaitopt.report.labels`). Nothing here draws; matplotlib is never imported.
"""

from __future__ import annotations

import json
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt import params as gait_params
from gaitopt.experiments import config as cfg
from gaitopt.experiments.records import utc_seconds
from gaitopt.experiments.results import RunResult, run_result
from gaitopt.experiments.schema import REEVAL, SEARCH, counts_as_fall
from gaitopt.experiments.store import Store
from gaitopt.numbering import shown
from gaitopt.report.labels import distinct_labels, label_for
from gaitopt.space import space_from_json


@dataclass(frozen=True)
class SearchPoint:
    """One search trial of an episode, as Fig. 5 draws it.

    ``reason`` is the trial's end: "reached", "fell", "timeout", "unstable" (counted
    as a fall), "stopped" (a robot run: short of d_exp, no fall) or "" (a synthetic
    problem: no such thing).
    """

    trial_index: int
    fitness: float
    fell: bool
    x: tuple[float, ...]
    reason: str = ""


@dataclass(frozen=True)
class StoredTrial:
    """One stored re-evaluation (enough to replay it: params and seed).

    ``speed_mps``: the trial's average speed (None for a synthetic problem);
    ``fell``: the robot fell (or the simulation became unstable).
    """

    individual: int
    repetition: int
    seed: int
    fitness: float
    params: dict[str, float] | None
    speed_mps: float | None = None
    fell: bool = False


@dataclass(frozen=True)
class RunData:
    """One run as the report needs it.

    Attributes:
        name: the run's name in the store (``pgrl-pr[budget_trials=20]``).
        configuration: the configuration's own name (``pgrl-pr``).
        label: how the paper labels it (``PR``).
        identity: the configuration as stored (``Configuration.identity()``).
        episodes_planned, episodes_done: of the protocol's E.
        search: per episode, its search trials in trial order.
        reevals: every re-evaluation, by (individual, repetition).
        result: the protocol's summary and best individual.
        first_utc, last_utc: when its first and last trial finished (ISO 8601, UTC;
            None: no trials yet).
        first_trial_s: how long that first trial took.
        trial_seconds: wall time of all its trials added up, on whatever worker.
        spans: each trial's (start, end) in seconds since the epoch, for the time a
            run was busy: its end is stored to the second (truncated), so the span
            runs from the stored end less the duration to the stored end plus 1 s.
    """

    name: str
    configuration: str
    label: str
    identity: dict[str, Any]
    episodes_planned: int
    episodes_done: int
    search: dict[int, tuple[SearchPoint, ...]]
    reevals: tuple[StoredTrial, ...]
    result: RunResult
    first_utc: str | None
    last_utc: str | None
    first_trial_s: float
    trial_seconds: float
    spans: tuple[tuple[float, float], ...] = ()

    @property
    def reeval_fitness(self) -> list[float]:
        """The E*K*R values of the box plot."""
        return [t.fitness for t in self.reevals]

    @property
    def n_search(self) -> int:
        return sum(len(v) for v in self.search.values())

    @property
    def is_reference(self) -> bool:
        """No search: the hand-tuned gait re-evaluated E*K*R times."""
        return self.identity.get("optimizer", {}).get("method") == cfg.REFERENCE_METHOD

    @property
    def is_robot(self) -> bool:
        return self.identity.get("problem") is None

    @property
    def elapsed_s(self) -> float | None:
        """From the start of its first trial to the end of its last (wall clock).

        Pauses between an interruption and the resume are included.
        """
        if self.first_utc is None or self.last_utc is None:
            return None
        return utc_seconds(self.last_utc) - utc_seconds(self.first_utc) + self.first_trial_s


@dataclass(frozen=True)
class Experiment:
    """The runs of one configuration file, in the file's order."""

    name: str
    description: str
    source: str
    runs: tuple[RunData, ...]

    def run(self, name: str) -> RunData:
        for r in self.runs:
            if r.name == name:
                return r
        raise KeyError(f"no run {name!r} in {self.name}; known: {', '.join(self.names)}")

    @property
    def names(self) -> list[str]:
        return [r.name for r in self.runs]

    def best_run(self) -> RunData | None:
        """The robot run whose best individual has the highest re-evaluated mean."""
        scored = [r for r in self.runs if r.is_robot and r.result.best is not None and r.reevals]
        if not scored:
            return None
        return max(scored, key=lambda r: r.result.best_mean or 0.0)


_BUILTIN_FOLDER = ("gaitopt", "experiments", "configs")
"""Where a gaitopt checkout or installation keeps its built-in configuration files."""


def _group_of(source: str) -> tuple[str, str, list[str]]:
    """(name, description, configuration names in order) of a configuration file.

    A run made from a built-in configuration (``.../gaitopt/experiments/configs/NAME.toml``
    of any checkout) is described by this installation's built-in group, so that a
    report reads the same on every machine: the file of the checkout it ran from may
    be older, or absent. Neither the description nor the order is part of a run's
    identity.
    """
    path = Path(source)
    builtin = cfg.builtin_groups().get(path.stem)
    if builtin is not None and path.parent.parts[-3:] == _BUILTIN_FOLDER:
        group = builtin
    else:
        try:
            group = cfg.load_file(source)
        except cfg.ConfigError:
            if builtin is None:
                return path.stem, "", []
            group = builtin
    return path.stem, group.description, [c.name for c in group.configurations]


def load_experiments(store: Store) -> list[Experiment]:
    """Every experiment in ``store`` with all its runs, in the order they were created."""
    rows: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in store.iter_trials():
        rows[row["run"]].append(row)
    by_source: dict[str, list[RunData]] = defaultdict(list)
    for info in store.runs():
        by_source[info.source].append(_run_data(store, info, rows.get(info.name, [])))
    experiments = []
    for source, runs in by_source.items():
        name, description, order = _group_of(source)

        def position(run: RunData, order: list[str] = order) -> tuple[int, str]:
            if run.configuration in order:
                return order.index(run.configuration), run.name
            return len(order), run.name

        ordered = sorted(runs, key=position)
        labels = distinct_labels([(r.name, r.configuration, r.label) for r in ordered])
        ordered = [replace(r, label=label) for r, label in zip(ordered, labels, strict=True)]
        experiments.append(Experiment(name, description, source, tuple(ordered)))
    return _unique_names(experiments)


def load_run(store: Store, run: str) -> RunData:
    """One run of ``store`` as the report draws it (``gaitopt robot status``'s Fig. 5).

    Raises:
        KeyError: no run ``run`` in ``store``.
    """
    info = next((i for i in store.runs() if i.name == run), None)
    if info is None:
        raise KeyError(f"{store.path}: no run {run!r}")
    return _run_data(store, info, list(store.iter_trials(run)))


def _unique_names(experiments: list[Experiment]) -> list[Experiment]:
    """Two files of the same stem (``a/fig3.toml``, ``b/fig3.toml``) get ``fig3``, ``fig3-2``."""
    seen: dict[str, int] = {}
    out = []
    for e in experiments:
        seen[e.name] = seen.get(e.name, 0) + 1
        name = e.name if seen[e.name] == 1 else f"{e.name}-{seen[e.name]}"
        out.append(Experiment(name, e.description, e.source, e.runs))
    return out


def _run_data(store: Store, info: Any, rows: list[dict[str, Any]]) -> RunData:
    search: dict[int, list[SearchPoint]] = defaultdict(list)
    reevals: list[StoredTrial] = []
    for r in rows:
        if r["phase"] == SEARCH:
            search[r["episode"]].append(
                SearchPoint(
                    int(r["trial_index"]),
                    float(r["fitness"]),
                    counts_as_fall(r["fell"], r["reason"]),
                    tuple(json.loads(r["x"])),
                    r["reason"] or "",
                )
            )
        elif r["phase"] == REEVAL:
            reevals.append(
                StoredTrial(
                    int(r["individual"]),
                    int(r["repetition"]),
                    int(r["seed"]),
                    float(r["fitness"]),
                    None if r["params"] is None else json.loads(r["params"]),
                    None if r.get("speed_mps") is None else float(r["speed_mps"]),
                    counts_as_fall(r.get("fell"), r.get("reason")),
                )
            )
    finished = sorted(rows, key=lambda r: r["finished_utc"])
    identity = info.identity
    configuration = identity.get("name", info.configuration)
    return RunData(
        name=info.name,
        configuration=configuration,
        label=label_for(configuration),
        identity=identity,
        episodes_planned=info.episodes_planned,
        episodes_done=info.episodes_done,
        search={e: tuple(sorted(v, key=lambda p: p.trial_index)) for e, v in search.items()},
        reevals=tuple(sorted(reevals, key=lambda t: (t.individual, t.repetition))),
        result=run_result(store, info.name),
        first_utc=finished[0]["finished_utc"] if finished else None,
        last_utc=finished[-1]["finished_utc"] if finished else None,
        first_trial_s=float(finished[0]["duration_s"]) if finished else 0.0,
        trial_seconds=float(sum(r["duration_s"] for r in rows)),
        spans=tuple(
            (end - float(r["duration_s"]), end + 1.0)
            for r in rows
            for end in (utc_seconds(r["finished_utc"]),)
        ),
    )


def busy_seconds(spans: Sequence[tuple[float, float]]) -> float:
    """Wall time covered by at least one of the intervals ``spans`` ((start, end), s).

    The time a run (or a group of runs) was running, without the pauses between
    working sessions.
    """
    total = 0.0
    current_start = current_end = None
    for start, end in sorted(spans):
        if current_end is None or start > current_end:
            if current_end is not None:
                total += current_end - current_start
            current_start, current_end = start, end
        else:
            current_end = max(current_end, end)
    if current_end is not None:
        total += current_end - current_start
    return total


# --- Fig. 5: fitness over an episode -------------------------------------------------------


def running_best(points: Sequence[SearchPoint]) -> np.ndarray:
    """Best mean fitness of any vector tried so far, after each trial; shape (n,).

    A vector tried several times (PGRL's sequential sampling, random search's three
    trials) counts with the mean of its trials so far: the protocol's own ranking.
    """
    means: dict[tuple[float, ...], tuple[float, int]] = {}  # x -> (sum, count)
    out = np.empty(len(points))
    best = -np.inf
    for i, p in enumerate(points):
        total, count = means.get(p.x, (0.0, 0))
        was_best = count > 0 and total / count == best
        means[p.x] = (total + p.fitness, count + 1)
        mean = (total + p.fitness) / (count + 1)
        if mean >= best:
            best = mean
        elif was_best:  # the leader's mean fell: look for the new leader
            best = max(s / n for s, n in means.values())
        out[i] = best
    return out


def individual_reevals(run: RunData, individual: int) -> list[float]:
    return [t.fitness for t in run.reevals if t.individual == individual]


def episode_best_individual(run: RunData, episode: int) -> tuple[int, list[float]] | None:
    """The episode's re-evaluated individual with the best mean, with its values."""
    best: tuple[int, list[float]] | None = None
    for ind in {t.individual for t in run.reevals}:
        values = individual_reevals(run, ind)
        if _episode_of(run, ind) != episode or not values:
            continue
        if best is None or np.mean(values) > np.mean(best[1]):
            best = (ind, values)
    return best


def reeval_episodes(run: RunData) -> list[int]:
    """The episode (stored index) of each re-evaluation, aligned with
    ``run.reeval_fitness``; the hand-tuned reference's repetitions are cut into groups
    of K x R in repetition order, the same sizes as a search's episodes."""
    protocol = run.identity["protocol"]
    group_size = int(protocol["top_k"]) * int(protocol["reevals"])
    reference = run.identity["optimizer"]["method"] == cfg.REFERENCE_METHOD
    return [
        t.repetition // group_size if reference else _episode_of(run, t.individual)
        for t in run.reevals
    ]


def episode_medians(run: RunData) -> list[float]:
    """The median re-evaluated fitness of each episode, in episode order.

    An episode is the independent unit of the protocol: its K individuals come from
    one search, so its K x R re-evaluations are not independent draws. The
    hand-tuned reference (one gait, E x K x R repetitions) is cut into E groups of
    K x R repetitions (:func:`reeval_episodes`).
    """
    groups: dict[int, list[float]] = defaultdict(list)
    for episode, t in zip(reeval_episodes(run), run.reevals, strict=True):
        groups[episode].append(t.fitness)
    return [float(np.median(groups[e])) for e in sorted(groups)]


def _episode_of(run: RunData, individual: int) -> int:
    top_k = int(run.identity["protocol"]["top_k"])
    return individual // top_k  # Individual numbers are episode * K + rank


# --- Table II: initial and final values ----------------------------------------------------


@dataclass(frozen=True)
class ParameterRow:
    """One row of Table II."""

    name: str
    symbol: str
    unit: str
    low: float
    high: float
    initial: float
    final: float
    searched: bool


def gait_scale(identity: dict[str, Any]) -> gait_params.GaitScale | None:
    """How the gait's ranges of a run's robot differ from Table I's (None: they do not;
    Jupp as built, a synthetic problem), as the run's objective scaled them.

    Raises:
        ValueError: a robot that cannot be built (a file robot's file gone or edited
            since the run was stored); one line.
    """
    from gaitopt.definition.robot import robot_from_dict

    if identity.get("problem") is not None:
        return None
    stored = (identity.get("trial") or {}).get("robot")
    if not stored:
        return None  # stored before a trial named its robot: Jupp as built
    scale = robot_from_dict(stored).gait_scale()
    return None if scale.is_reference else scale


def base_gait(identity: dict[str, Any]) -> gait_params.GaitParams:
    """The gait a run starts from: the hand-tuned one (scaled to the run's robot) with
    the configuration's ``base`` (as ``gaitopt.experiments.objectives.base_gait``).

    A run of a declared space of Table I's parameters starts from the hand-tuned gait
    with the declared defaults and fixed values.
    """
    if identity.get("space") is not None:
        space = space_from_json(identity["space"])
        defaults = {p.name: p.default if p.searched else p.fixed for p in space.parameters}
        return gait_params.DEFAULTS.replace(**defaults)
    scale = gait_scale(identity)
    return gait_params.with_overrides(
        gait_params.scaled_defaults(scale),
        dict(identity.get("base") or []),
        gait_params.scaled_parameters(scale),
    )


def parameter_table(identity: dict[str, Any], final: dict[str, float]) -> list[ParameterRow]:
    """Table II for a run: every parameter's range, start and final value (physical units).

    The searched parameters come first, in the set's order, then the fixed ones. A
    declared space gives its own parameters, ranges and defaults (its names as symbols);
    a run on a robot other than Jupp its robot's scaled ranges.
    """
    if identity.get("space") is not None:
        space = space_from_json(identity["space"])
        return [
            ParameterRow(
                p.name,
                p.name,
                p.unit,
                p.low,
                p.high,
                float(p.default if p.searched else p.fixed),
                float(final.get(p.name, p.default if p.searched else p.fixed)),
                p.searched,
            )
            for p in space.parameters
        ]
    start = base_gait(identity)
    table = {p.name: p for p in gait_params.scaled_parameters(gait_scale(identity))}
    searched = list(identity.get("parameter_set") or [])
    names = searched + [p.name for p in gait_params.TABLE_I if p.name not in searched]
    rows = []
    for name in names:
        p = table[name]
        rows.append(
            ParameterRow(
                name,
                p.symbol,
                p.unit,
                p.low,
                p.high,
                float(getattr(start, name)),
                float(final.get(name, getattr(start, name))),
                name in searched,
            )
        )
    return rows


# --- replaying a stored gait ---------------------------------------------------------------


@dataclass(frozen=True)
class StoredGait:
    """A gait from the store, with what is needed to replay one of its trials exactly.

    Attributes:
        run, episode, individual: where it comes from (individual None: an episode's
            search best without re-evaluations).
        params: all 13 parameters, physical units.
        trial: the run's trial definition as stored (``TrialDefinition.identity``).
        seed: the seed of the stored trial to replay.
        stored_fitness: that trial's stored fitness (None if none was stored).
        mean_fitness: mean over the individual's re-evaluations (or episode trials).
        samples: how many trials that mean rests on.
        label: the run's configuration as the paper names it (``PSO 1``).
    """

    run: str
    episode: int
    individual: int | None
    params: dict[str, float]
    trial: dict[str, Any]
    seed: int
    stored_fitness: float | None
    mean_fitness: float | None
    samples: int
    label: str = ""

    def trial_settings(self) -> Any:
        """The ``TrialDefinition`` the run's trials used."""
        return trial_settings(self.trial)


def trial_settings(trial: dict[str, Any]) -> Any:
    """The ``TrialDefinition`` of a run's stored trial entry (``identity["trial"]``)."""
    from gaitopt.definition.trial import definition_from_dict, upgrade_trial_identity

    return definition_from_dict(upgrade_trial_identity(trial))


class GaitLookupError(LookupError):
    """The asked-for gait is not in the store; the message says what is."""


def stored_gait(store: Store, run: str, episode: int | None = None) -> StoredGait:
    """The best gait of ``run`` (or of one of its episodes), ready to replay.

    The best is the re-evaluated individual with the highest mean; the replayed trial
    is its re-evaluation whose fitness is nearest that mean (a typical trial, not
    its luckiest). An episode without re-evaluations yet gives its search best.

    Raises:
        GaitLookupError: no such run, a synthetic run, or nothing stored yet.
    """
    infos = {i.name: i for i in store.runs()}
    if run not in infos:
        known = ", ".join(infos) or "none"
        raise GaitLookupError(f"{store.path}: no run {run!r}; runs: {known}")
    info = infos[run]
    identity = info.identity
    if identity.get("problem") is not None:
        raise GaitLookupError(f"run {run!r} is a synthetic problem, not a gait")
    rows = list(store.iter_trials(run))
    data = _run_data(store, info, rows)
    candidates = [
        (ind, vals)
        for ind in sorted({t.individual for t in data.reevals})
        if (vals := individual_reevals(data, ind))
        and (episode is None or _episode_of(data, ind) == episode)
    ]
    if candidates:
        individual, values = max(candidates, key=lambda c: float(np.mean(c[1])))
        mean = float(np.mean(values))
        trials = [t for t in data.reevals if t.individual == individual]
        typical = min(trials, key=lambda t: (abs(t.fitness - mean), t.repetition))
        params = typical.params or _physical(identity, _individual_x(store, run, individual))
        return StoredGait(
            run,
            _episode_of(data, individual),
            individual,
            params,
            identity["trial"],
            typical.seed,
            typical.fitness,
            mean,
            len(values),
            data.label,
        )
    episodes = sorted(data.search) if episode is None else [episode]
    for e in episodes:
        best = store.episode_best(run, e) or _best_so_far(store, run, e)
        if best is None:
            continue
        x, mean, samples = best
        first = next(
            (
                r
                for r in rows
                if r["phase"] == SEARCH
                and r["episode"] == e
                and tuple(json.loads(r["x"])) == tuple(x)
            ),
            None,
        )
        sent = None if first is None or identity.get("space") else first["params"]
        return StoredGait(
            run,
            e,
            None,
            json.loads(sent) if sent else _physical(identity, x),  # what the trial walked
            identity["trial"],
            int(first["seed"]) if first else 0,
            float(first["fitness"]) if first else None,
            mean,
            samples or 0,
            data.label,
        )
    where = f"episode {shown(episode)} of run {run!r}" if episode is not None else f"run {run!r}"
    raise GaitLookupError(f"{where} has no trials in {store.path} yet")


def _best_so_far(store: Store, run: str, episode: int) -> tuple[list[float], float, int] | None:
    """An unfinished episode's best vector by its mean so far (as the protocol ranks
    individuals), its mean and samples; None before its first trial. A robot run's
    single episode is unfinished until its budget is spent."""
    from gaitopt.experiments.protocol import candidates

    ranked = candidates(store.search_trials(run, episode).values())
    if not ranked:
        return None
    return list(ranked[0].x), ranked[0].mean_fitness, ranked[0].n_samples


def _individual_x(store: Store, run: str, individual: int) -> tuple[float, ...]:
    for ind in store.individuals(run):
        if ind.individual == individual:
            return ind.x
    raise GaitLookupError(f"run {run!r} has no individual {individual}")


def _physical(identity: dict[str, Any], x: Sequence[float]) -> dict[str, float]:
    if identity.get("space") is not None:
        space = space_from_json(identity["space"])
        values = space.values(x)
        if space.not_walkable() is not None:
            return values.as_dict()
        return space.gait(values, base_gait(identity)).as_dict()
    pset = gait_params.ParameterSet(
        "searched", tuple(identity["parameter_set"]), gait_scale(identity)
    )
    unit = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    return pset.to_physical(unit, base_gait(identity)).as_dict()
