"""Where the gaits of a stress test come from: the hand-tuned gait changed by ``--set``,
a JSON file of named gaits, and the recommendations of stored runs.

Every gait is checked (names, units, ranges of Table I, or of the stress test's robot:
its scaled ranges) before anything walks. On a file robot the hand-tuned gait is
Jupp's scaled to it (:func:`gaitopt.params.scaled_defaults`), and a stored run's gaits
must be that robot's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from gaitopt import inputs
from gaitopt import params as gait_params
from gaitopt.definition.robot import NOMINAL, RobotChoice
from gaitopt.numbering import shown
from gaitopt.stress.walks import Gait

HAND_TUNED = "hand-tuned"
MAX_GAITS = 100


class GaitSourceError(ValueError):
    """A gait that cannot be walked; the message says which and why."""


def parse_assignments(items: Sequence[str], robot: RobotChoice = NOMINAL) -> dict[str, float]:
    """``--set`` values by parameter name (:func:`gaitopt.params.parse_assignments`),
    in ``robot``'s ranges; a bad one is a :class:`GaitSourceError`."""
    try:
        return gait_params.parse_assignments(items, robot.parameters())
    except ValueError as err:
        raise GaitSourceError(str(err)) from None


def hand_tuned(
    assignments: Mapping[str, float] | None = None, robot: RobotChoice = NOMINAL
) -> Gait:
    """The hand-tuned gait of ``robot`` (Jupp's, scaled to a file robot), or it with
    ``assignments`` (physical values by name)."""
    if not assignments:
        return Gait(HAND_TUNED, gait_params.scaled_defaults(robot.gait_scale()))
    params = _checked(dict(assignments), "--set", robot)
    text = ",".join(f"{k}={v:g}" for k, v in assignments.items())
    return Gait(f"{HAND_TUNED} with {text}", params)


def from_json_file(path: Path | str, robot: RobotChoice = NOMINAL) -> list[Gait]:
    """Named gaits from ``{"NAME": {"psi": 1.8, ...}, ...}`` (physical units, in
    ``robot``'s ranges; parameters left out keep its hand-tuned values)."""
    path = Path(path)
    try:
        data = inputs.read_json(path, "file of gaits")
    except ValueError as exc:
        raise GaitSourceError(str(exc)) from None
    if not isinstance(data, dict) or not data:
        raise GaitSourceError(f'{path}: expected an object of named gaits, {{"NAME": {{...}}}}')
    gaits = []
    for name, values in data.items():
        if not isinstance(values, dict):
            raise GaitSourceError(f"{path}: gait {name!r}: expected an object of parameters")
        gaits.append(Gait(str(name), _checked(values, f"{path}: gait {name!r}", robot)))
    return gaits


def _checked(
    values: Mapping[str, Any], where: str, robot: RobotChoice = NOMINAL
) -> gait_params.GaitParams:
    for key, value in values.items():
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise GaitSourceError(f"{where}: {key} must be a finite number, got {value!r}")
    table = robot.parameters()
    try:
        start = gait_params.scaled_defaults(robot.gait_scale())
        params = gait_params.with_overrides(start, dict(values), table)
        params.validate(table)
    except (KeyError, ValueError) as exc:
        raise GaitSourceError(f"{where}: {exc.args[0] if exc.args else exc}") from None
    return params


def recommended(
    db: Path | str,
    run: str,
    *,
    episode: int | None = None,
    at: int | None = None,
    robot: RobotChoice = NOMINAL,
) -> list[Gait]:
    """The optimiser's own recommendation of each finished episode of ``run`` (or of
    episode ``episode``, numbered from 1), after ``at`` trials (default: its budget).
    The run must have walked ``robot`` (a file robot: its file's digest; its variants
    too), whose ranges its gaits are in.

    Raises:
        GaitSourceError: no such database or run, a run that has no gaits (a synthetic
            problem, a reference, a robot run), a run of another robot, an episode not
            finished (with ``at`` below the budget: not yet at trial ``at``), a bad ``at``.
    """
    from gaitopt.experiments import config as cfg
    from gaitopt.experiments import reevaluate
    from gaitopt.experiments.opening import open_store
    from gaitopt.experiments.store import StoreError

    try:
        with open_store(db, create=False, read_only=True) as store:
            infos = {i.name: i for i in store.runs()}
            if run not in infos:
                known = ", ".join(infos) or "none"
                raise GaitSourceError(f"{db}: no run {run!r}; runs: {known}")
            info = infos[run]
            if info.identity.get("problem") is not None:
                raise GaitSourceError(f"run {run!r} is a synthetic problem, not a gait")
            _check_robot(run, info.identity, robot)
            target = reevaluate.target(store, info)
            if target is None:
                raise GaitSourceError(reevaluate.left_out(info).replace("; left out", ""))
            episodes = target.episodes
            budget = target.plan.config.budget_trials
            n = budget if at is None else at
            if not 1 <= n <= budget:
                raise GaitSourceError(f"--at {n}: run {run!r} has {budget} trials per episode")
            running: tuple[int, ...] = ()
            if n < budget:  # an episode still running has its recommendation after n, too
                episodes, running = _reached(
                    store, run, info.episodes_planned, n, episodes, episode
                )
            elif episode is not None:
                if episode - 1 not in episodes:
                    done = ", ".join(str(shown(e)) for e in episodes) or "none"
                    raise GaitSourceError(
                        f"run {run!r} has no finished episode {episode}; finished: {done}"
                    )
                episodes = (episode - 1,)
            one = reevaluate.Target(target.plan, tuple(episodes), ())
            picks = [
                c for c in reevaluate.choices(store, one, [n]) if c.kind == reevaluate.RECOMMENDED
            ]
            for e in running:
                try:
                    found = reevaluate.choices(
                        store, reevaluate.Target(target.plan, (e,)), [n], whole=False
                    )
                except reevaluate.TrialNotStored:  # the batch of its trial n is not all stored
                    if episode is None:
                        continue
                    raise GaitSourceError(
                        f"run {run!r}: episode {episode} has not got to the end of the batch "
                        f"its trial {n} belongs to yet"
                    ) from None
                picks += [c for c in found if c.kind == reevaluate.RECOMMENDED]
    except (StoreError, cfg.ConfigError, reevaluate.ReplayError) as exc:
        raise GaitSourceError(str(exc)) from None
    suffix = "" if n == budget else f" @{n}"
    gaits = []
    for choice in sorted(picks, key=lambda c: c.episode):
        values = target.plan.objective.physical(choice.x)
        gaits.append(
            Gait(
                f"{run} e{shown(choice.episode)}{suffix}",
                gait_params.GaitParams(**values),
                step_feedback=target.plan.config.trial.step_feedback,
            )
        )
    return gaits


def _reached(
    store: Any, run: str, planned: int, n: int, done: Sequence[int], episode: int | None
) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """(finished, still running) episodes (from 0) of ``run`` whose first ``n`` search
    trials are all stored; with ``episode`` (from 1) that one only, refused if it has
    not got so far. (A running episode's recommendation after ``n`` needs the whole
    batch of its trial ``n`` too: the caller's replay checks that.)"""
    wanted = range(planned) if episode is None else (episode - 1,)
    finished, running = [], []
    for e in wanted:
        if e in done:
            finished.append(e)
        elif all(i in (trials := store.search_trials(run, e)) for i in range(n)) and trials:
            running.append(e)
    if episode is not None and not finished and not running:
        raise GaitSourceError(f"run {run!r}: episode {episode} has not got to trial {n} yet")
    return tuple(finished), tuple(running)


def _check_robot(run: str, identity: Mapping[str, Any], robot: RobotChoice) -> None:
    """A run's gaits walk the stress test's robot only if the run walked it (the same
    registry robot, or a file of the same content; overrides aside)."""
    stored = (identity.get("trial") or {}).get("robot") or {}
    name, file = str(stored.get("name", "jupp")), str(stored.get("file", ""))
    digest = str(stored.get("sha256", ""))
    if file and robot.file:
        if digest == robot.sha256:
            return
        why = f"its file {file} as it was then (digest {digest[:12]}, now {robot.sha256[:12]})"
    elif not file and not robot.file and name == robot.name:
        return
    else:
        why = f"robot {name}" + (f" ({file})" if file else "")
    hint = (
        "stress it on the file it ran with"
        if file and robot.file
        else f"give --robot {file}"
        if file
        else "leave --robot out"
    )
    raise GaitSourceError(
        f"run {run!r} walked {why}, not robot {robot.name}"
        f"{f' ({robot.file})' if robot.file else ''}: its gaits are that robot's; {hint}"
    )


def check_count(gaits: Sequence[Gait]) -> None:
    if len(gaits) > MAX_GAITS:
        raise GaitSourceError(f"{len(gaits)} gaits, at most {MAX_GAITS} in one stress test")
    names = [g.name for g in gaits]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise GaitSourceError(f"gait name {twice[0]!r} given twice")
