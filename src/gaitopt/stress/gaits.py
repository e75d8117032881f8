"""Where the gaits of a stress test come from: the hand-tuned gait changed by ``--set``,
a JSON file of named gaits, and the recommendations of stored runs.

Every gait is checked (names, units, ranges of Table I) before anything walks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from gaitopt import inputs
from gaitopt import params as gait_params
from gaitopt.numbering import shown
from gaitopt.stress.walks import Gait

HAND_TUNED = "hand-tuned"
MAX_GAITS = 100


class GaitSourceError(ValueError):
    """A gait that cannot be walked; the message says which and why."""


def parse_assignments(items: Sequence[str]) -> dict[str, float]:
    """``--set`` values by parameter name (:func:`gaitopt.params.parse_assignments`);
    a bad one is a :class:`GaitSourceError`."""
    try:
        return gait_params.parse_assignments(items)
    except ValueError as err:
        raise GaitSourceError(str(err)) from None


def hand_tuned(assignments: Mapping[str, float] | None = None) -> Gait:
    """The hand-tuned gait, or it with ``assignments`` (physical values by name)."""
    if not assignments:
        return Gait(HAND_TUNED, gait_params.DEFAULTS)
    params = _checked(dict(assignments), "--set")
    text = ",".join(f"{k}={v:g}" for k, v in assignments.items())
    return Gait(f"{HAND_TUNED} with {text}", params)


def from_json_file(path: Path | str) -> list[Gait]:
    """Named gaits from ``{"NAME": {"psi": 1.8, ...}, ...}`` (physical units; parameters
    left out keep their hand-tuned values)."""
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
        gaits.append(Gait(str(name), _checked(values, f"{path}: gait {name!r}")))
    return gaits


def _checked(values: Mapping[str, Any], where: str) -> gait_params.GaitParams:
    for key, value in values.items():
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise GaitSourceError(f"{where}: {key} must be a finite number, got {value!r}")
    try:
        params = gait_params.with_overrides(gait_params.DEFAULTS, dict(values))
        params.validate()
    except (KeyError, ValueError) as exc:
        raise GaitSourceError(f"{where}: {exc.args[0] if exc.args else exc}") from None
    return params


def recommended(
    db: Path | str, run: str, *, episode: int | None = None, at: int | None = None
) -> list[Gait]:
    """The optimiser's own recommendation of each finished episode of ``run`` (or of
    episode ``episode``, numbered from 1), after ``at`` trials (default: its budget).

    Raises:
        GaitSourceError: no such database or run, a run that has no gaits (a synthetic
            problem, a reference, a robot run), an episode not finished, a bad ``at``.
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
            target = reevaluate.target(store, info)
            if target is None:
                raise GaitSourceError(reevaluate.left_out(info).replace("; left out", ""))
            episodes = target.episodes
            if episode is not None:
                if episode - 1 not in episodes:
                    done = ", ".join(str(shown(e)) for e in episodes) or "none"
                    raise GaitSourceError(
                        f"run {run!r} has no finished episode {episode}; finished: {done}"
                    )
                episodes = (episode - 1,)
            budget = target.plan.config.budget_trials
            n = budget if at is None else at
            if not 1 <= n <= budget:
                raise GaitSourceError(f"--at {n}: run {run!r} has {budget} trials per episode")
            one = reevaluate.Target(target.plan, tuple(episodes), ())
            picks = [
                c for c in reevaluate.choices(store, one, [n]) if c.kind == reevaluate.RECOMMENDED
            ]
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


def check_count(gaits: Sequence[Gait]) -> None:
    if len(gaits) > MAX_GAITS:
        raise GaitSourceError(f"{len(gaits)} gaits, at most {MAX_GAITS} in one stress test")
    names = [g.name for g in gaits]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise GaitSourceError(f"gait name {twice[0]!r} given twice")
