"""The field protocol's steps over a robot run, free of HTTP (``gaitopt robot serve``).

Every step is one of :class:`~gaitopt.lab.session.Session`'s (``next``, ``record``,
``discard``, ``void``, ``progress``): this module only reads the JSON bodies a robot
or the operator page sends, and makes the steps *idempotent by trial number*, so
that a client that lost an answer can send the same body again:

- a record names its ``trial`` (and ``attempt``, as the request gave it). Sent again
  after it was stored, with the same values, it is answered as the first time with
  ``"duplicate": true`` and stores nothing; with other values, or for a trial that is
  not the pending one, it is a :class:`Conflict` (HTTP 409);
- a discard names the ``attempt`` it drops: a second one for an attempt already
  dropped with the same reason is a duplicate;
- a void sent again for a trial whose latest void has the same reason and which is
  not recorded again since is a duplicate.

Bodies with missing, mistyped or impossible values raise :class:`BadInput` (HTTP 400)
before the run is read; the run's own checks (a distance beyond d_exp, a speed above
v_max) raise ``RecordError``, also 400. Nothing is written then.

The answers are JSON objects (see docs/real-robot.md, "On the field").
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gaitopt.experiments.records import TrialRecord
from gaitopt.lab import journal
from gaitopt.lab.measurement import (
    Measurement,
    RecordError,
    TrackedTrial,
    check_measurement,
    from_projection,
)
from gaitopt.lab.session import EPISODE, Session, SessionError
from gaitopt.lab.track import Track, parse_csv, project
from gaitopt.report.data import SearchPoint, running_best

PROTOCOL = "gaitopt-field/1"
MAX_WHY_CHARS = 500
SAME_VALUE_RTOL = 1e-12


class BadInput(ValueError):
    """A body that is not a valid step (HTTP 400); nothing was read or written."""


class Conflict(ValueError):
    """A step that contradicts the run's state (HTTP 409); nothing was written."""


# --- reading bodies ------------------------------------------------------------------------


def _field(body: dict[str, Any], name: str, kinds: type | tuple[type, ...], required: bool) -> Any:
    if name not in body or body[name] is None:
        if required:
            raise BadInput(f"{name!r} is missing")
        return None
    value = body[name]
    if isinstance(value, bool) and bool not in (kinds if isinstance(kinds, tuple) else (kinds,)):
        raise BadInput(f"{name!r} must be a number, got {value!r}")
    if not isinstance(value, kinds):
        raise BadInput(f"{name!r} has the wrong type: {value!r}")
    return value


def _trial_number(body: dict[str, Any], name: str = "trial", required: bool = True) -> int | None:
    value = _field(body, name, int, required)
    if value is not None and value < 1:
        raise BadInput(f"{name!r} counts from 1, got {value}")
    return value


def _number(body: dict[str, Any], name: str) -> float:
    value = float(_field(body, name, (int, float), True))
    if not math.isfinite(value):
        raise BadInput(f"{name!r} must be a finite number, got {value!r}")
    return value


def _why(body: dict[str, Any]) -> str:
    why = " ".join(str(_field(body, "why", str, True)).split())
    if not why:
        raise BadInput("'why' is empty: say why")
    if len(why) > MAX_WHY_CHARS:
        raise BadInput(f"'why' is longer than {MAX_WHY_CHARS} characters")
    return why


def _track(body: dict[str, Any]) -> Track:
    """A track from ``"track": {"t": [...], "x": [...], "y": [...]}`` or ``"track_csv"``."""
    if "track_csv" in body:
        text = _field(body, "track_csv", str, True)
        return parse_csv(text, where="track_csv")
    track = _field(body, "track", dict, True)
    columns = []
    for key in ("t", "x", "y"):
        values = track.get(key)
        if not isinstance(values, list) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in values
        ):
            raise BadInput(f"track: {key!r} must be a list of numbers")
        columns.append(np.asarray(values, dtype=float))
    if len({len(c) for c in columns}) != 1:
        raise BadInput("track: 't', 'x' and 'y' must be of the same length")
    return Track(*columns)  # TrackError for times that go backwards, NaN, < 2 rows


def parse_result(body: dict[str, Any]) -> Measurement | TrackedTrial:
    """The trial's result in a record body: distance and time, or a track; and ``fell``.

    Raises:
        BadInput: missing or mistyped fields, both or neither of the two forms.
        RecordError, TrackError: values no trial can have.
    """
    fell = _field(body, "fell", bool, False) or False
    has_track = "track" in body or "track_csv" in body
    has_numbers = "distance_m" in body or "time_s" in body
    if has_track and has_numbers:
        raise BadInput("give either 'track' (or 'track_csv') or 'distance_m' and 'time_s'")
    if has_track:
        return TrackedTrial(_track(body), fell)
    if not has_numbers:
        raise BadInput("give 'distance_m' and 'time_s' (or a 'track')")
    result = Measurement(_number(body, "distance_m"), _number(body, "time_s"), fell)
    check_measurement(result)
    return result


def _object(body: Any) -> dict[str, Any]:
    if not isinstance(body, dict):
        raise BadInput("the body must be a JSON object")
    return body


# --- the steps -------------------------------------------------------------------------------


def next_gait(session: Session) -> dict[str, Any]:
    """``GET /api/next``: hand out the pending request (the same one until it is answered).

    Returns ``{"finished": false, "request": {the request file's fields}, "previous":
    {params of the last recorded trial, or null}}``, or ``{"finished": true, ...}``.
    """
    request = session.next()
    if request is None:
        progress = session.progress()
        return {"protocol": PROTOCOL, "finished": True, "run": session.run,
                "recorded": progress.recorded}  # fmt: skip
    return {
        "protocol": PROTOCOL,
        "finished": False,
        "request": request.as_json(),
        "previous": _previous_params(session, request.trial),
    }


def record(session: Session, body: Any, *, worker: str) -> dict[str, Any]:
    """``POST /api/record``: store the result of trial ``body["trial"]`` once.

    Raises:
        BadInput, RecordError, TrackError: a bad body (400).
        Conflict: the trial is not pending, or was recorded with other values (409).
    """
    body = _object(body)
    trial = _trial_number(body)
    attempt = _trial_number(body, "attempt", required=False)
    result = parse_result(body)
    assert trial is not None
    stored = session.store.search_trials(session.run, EPISODE).get(trial - 1)
    if stored is not None:
        return _already_recorded(session, stored, trial, attempt, result)
    pending = session.pending()
    if pending is None:
        raise Conflict(f"run {session.run!r} is finished: trial {trial} is not pending")
    if pending.trial != trial:
        raise Conflict(f"trial {trial} is not pending; the pending trial is {pending.trial}")
    if journal.issued(session.store, session.run, trial - 1) is None:
        raise Conflict(f"trial {trial} is not handed out yet: GET /api/next first, walk it")
    if attempt is not None and attempt != pending.attempt:
        raise Conflict(
            f"trial {trial} attempt {attempt} was discarded or voided; the pending attempt "
            f"is {pending.attempt} (GET /api/next again)"
        )
    try:
        stored = session.record(result, trial=trial, worker=worker)
    except SessionError as exc:
        raise Conflict(str(exc)) from None
    return _record_answer(session, stored, duplicate=False)


def discard(session: Session, body: Any) -> dict[str, Any]:
    """``POST /api/discard``: drop the pending trial's attempt with a reason (asked again)."""
    body = _object(body)
    trial = _trial_number(body)
    attempt = _trial_number(body, "attempt", required=False)
    why = _why(body)
    pending = session.pending()
    if pending is not None and pending.trial == trial and attempt is not None:
        if attempt < pending.attempt:
            done = [
                d
                for d in journal.discards(session.store, session.run)
                if d.trial_index == trial - 1 and d.attempt == attempt
            ]
            if done and done[0].why == why:
                return _discard_answer(session, trial, attempt, why, duplicate=True)
            raise Conflict(
                f"trial {trial} attempt {attempt} is not pending; the pending attempt is "
                f"{pending.attempt}"
            )
        if attempt > pending.attempt:
            raise Conflict(
                f"trial {trial} has no attempt {attempt} yet; the pending attempt is "
                f"{pending.attempt}"
            )
    try:
        dropped = session.discard(why, trial=trial)
    except SessionError as exc:
        raise Conflict(str(exc)) from None
    return _discard_answer(session, trial, dropped, why, duplicate=False)


def void(session: Session, body: Any) -> dict[str, Any]:
    """``POST /api/void``: take back recorded trial ``body["trial"]`` with a reason."""
    body = _object(body)
    trial = _trial_number(body)
    assert trial is not None
    why = _why(body)
    and_later = _field(body, "and_later", bool, False) or False
    recorded = session.store.search_trials(session.run, EPISODE)
    if trial - 1 not in recorded:
        earlier = [
            v for v in journal.voids(session.store, session.run) if v.trial_index == trial - 1
        ]
        if earlier and earlier[-1].why == why:
            return _void_answer(session, [trial], why, duplicate=True)
    try:
        voided = session.void(trial, why, and_later=and_later)
    except SessionError as exc:
        raise Conflict(str(exc)) from None
    return _void_answer(session, voided, why, duplicate=False)


def status(session: Session) -> dict[str, Any]:
    """``GET /api/status``: where the run stands, for the operator page and scripts.

    ``gaitopt robot status --json``'s fields, plus ``trials_left``, ``running_best``
    (the best mean of any gait tried so far after each trial, as Fig. 5 draws it),
    ``reasons`` (each trial's end: reached, fell, stopped), ``pending_request`` (the
    request handed out and not yet answered, or null) and ``previous`` (the last
    recorded trial's parameters).
    """
    progress = session.progress()
    records = session.store.search_trials(session.run, EPISODE)
    ordered = [records[i] for i in sorted(records)]
    points = [
        SearchPoint(r.trial_index or 0, r.fitness, bool(r.outcome.get("fell")), r.x)
        for r in ordered
    ]
    out = progress.as_json()
    out["protocol"] = PROTOCOL
    out["trials_left"] = progress.budget_trials - progress.recorded
    out["running_best"] = [float(v) for v in running_best(points)] if points else []
    out["reasons"] = [str(r.outcome.get("reason", "")) for r in ordered]
    pending = session.pending() if progress.pending_issued else None
    out["pending_request"] = None if pending is None else pending.as_json()
    out["previous"] = (
        None if progress.pending is None else _previous_params(session, progress.pending)
    )
    return out


# --- answers ---------------------------------------------------------------------------------


def _previous_params(session: Session, trial: int) -> dict[str, Any] | None:
    """The last recorded trial before ``trial``: its number and parameters."""
    records = session.store.search_trials(session.run, EPISODE)
    earlier = [i for i in records if i < trial - 1]
    if not earlier:
        return None
    last = records[max(earlier)]
    return {"trial": max(earlier) + 1, "params": last.params}


def _outcome_json(record: TrialRecord) -> dict[str, Any]:
    o = record.outcome
    return {
        "trial": (record.trial_index or 0) + 1,
        "attempt": o.get("attempt", 1),
        "distance_m": o["distance_m"],
        "time_s": o["time_s"],
        "fell": bool(o["fell"]),
        "reason": o["reason"],
        "fitness": o["fitness"],
    }


def _record_answer(session: Session, stored: TrialRecord, *, duplicate: bool) -> dict[str, Any]:
    pending = session.pending()
    return {
        "protocol": PROTOCOL,
        "recorded": _outcome_json(stored),
        "duplicate": duplicate,
        "finished": pending is None,
        "next_trial": None if pending is None else pending.trial,
    }


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= SAME_VALUE_RTOL * max(1.0, abs(a), abs(b))


def _already_recorded(
    session: Session,
    stored: TrialRecord,
    trial: int,
    attempt: int | None,
    result: Measurement | TrackedTrial,
) -> dict[str, Any]:
    """A record for a stored trial: the same values sent again, or a conflict."""
    o = stored.outcome
    if isinstance(result, TrackedTrial):
        p = project(result.track, heading_deg=session.lab.heading_deg, d_exp_m=session.d_exp_m)
        try:
            measured = from_projection(p, fell=result.fell)
        except RecordError:
            measured = Measurement(p.distance_m, p.time_s, result.fell)
        same_source = o.get("source") == "track"
    else:
        measured, same_source = result, o.get("source") == "measurement"
    same = (
        same_source
        and (attempt is None or attempt == o.get("attempt", 1))
        and _same(measured.distance_m, float(o["distance_m"]))
        and _same(measured.time_s, float(o["time_s"]))
        and bool(measured.fell) == bool(o["fell"])
    )
    if same:
        return _record_answer(session, stored, duplicate=True)
    raise Conflict(
        f"trial {trial} is already recorded ({float(o['distance_m']):.3f} m in "
        f"{float(o['time_s']):.2f} s, {o['reason']}, attempt {o.get('attempt', 1)}); a "
        "retry sends the same values; to change it, void it first"
    )


def _discard_answer(
    session: Session, trial: int, attempt: int, why: str, *, duplicate: bool
) -> dict[str, Any]:
    pending = session.pending()
    return {
        "protocol": PROTOCOL,
        "discarded": {"trial": trial, "attempt": attempt, "why": why},
        "duplicate": duplicate,
        "next_trial": None if pending is None else pending.trial,
    }


def _void_answer(
    session: Session, voided: list[int], why: str, *, duplicate: bool
) -> dict[str, Any]:
    pending = session.pending()
    return {
        "protocol": PROTOCOL,
        "voided": voided,
        "why": why,
        "duplicate": duplicate,
        "next_trial": None if pending is None else pending.trial,
    }


__all__ = [
    "BadInput",
    "Conflict",
    "PROTOCOL",
    "discard",
    "next_gait",
    "parse_result",
    "record",
    "status",
    "void",
]
