"""The unattended runner: program mode, a driver instead of a person.

Each step is the operator's: :meth:`Session.next` (committed), the driver's trial,
:meth:`Session.record` (committed) or, for :class:`DiscardTrial`,
:meth:`Session.discard`. Stopping it at any moment loses at most the trial in
progress, which is asked for again on the next start.
"""

from __future__ import annotations

from collections.abc import Callable

from gaitopt.experiments.records import TrialRecord
from gaitopt.lab.driver import DiscardTrial, RobotDriver
from gaitopt.lab.measurement import RecordError
from gaitopt.lab.session import Session, SessionError
from gaitopt.lab.track import TrackError

MAX_DISCARDS_IN_A_ROW = 10
"""A driver discarding one trial this often in a row stops the run (it is stuck)."""


def run_unattended(
    session: Session,
    driver: RobotDriver,
    *,
    worker: str = "driver",
    max_trials: int | None = None,
    on_trial: Callable[[TrialRecord], None] | None = None,
    on_discard: Callable[[int, str], None] | None = None,
) -> int:
    """Run trials until the run is finished or ``max_trials`` are recorded.

    Returns:
        How many trials this call recorded.

    Raises:
        SessionError: the driver discarded one trial ``MAX_DISCARDS_IN_A_ROW`` times.
        RecordError: the driver returned a result the run refuses (NaN, None, a
            distance beyond d_exp, a bad track); the message says that the driver
            returned it and that the trial is still pending.
        Whatever the driver raises besides :class:`DiscardTrial` (nothing is stored
        for that trial).
    """
    recorded = 0
    in_a_row = 0
    while max_trials is None or recorded < max_trials:
        request = session.next()
        if request is None:
            break
        try:
            result = driver.run_trial(request)
        except DiscardTrial as discard:
            session.discard(discard.why or "discarded by the driver", trial=request.trial)
            if on_discard is not None:
                on_discard(request.trial, discard.why)
            in_a_row += 1
            if in_a_row >= MAX_DISCARDS_IN_A_ROW:
                raise SessionError(
                    f"the driver discarded trial {request.trial} {in_a_row} times in a row; "
                    "stopped (fix the setup, then run again)"
                ) from None
            continue
        in_a_row = 0
        try:
            record = session.record(result, trial=request.trial, worker=worker)
        except (RecordError, TrackError) as exc:
            raise RecordError(
                f"trial {request.trial}: the driver returned {_short(result)}, which is "
                f"refused: {exc}; nothing is stored and trial {request.trial} is still "
                "pending (fix the driver, then run the same command again)"
            ) from None
        recorded += 1
        if on_trial is not None:
            on_trial(record)
    return recorded


def _short(result: object, most: int = 80) -> str:
    """``repr(result)``, cut to ``most`` characters (a track holds many rows)."""
    text = repr(result)
    return text if len(text) <= most else text[: most - 3] + "..."
