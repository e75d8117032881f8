"""``gaitopt robot ...``: the operator's commands and program mode.

Argument parsing and printing only; the run itself is :mod:`gaitopt.lab`. Every
refusal (bad values, a record that does not answer the pending request, a malformed
track, an unknown run) is one line on stderr and exit code 2, and leaves the
database as it was: values are checked before the database is opened, and the
run's own checks before anything is written.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sqlite3
import sys
import traceback
from collections.abc import Callable
from pathlib import Path

from gaitopt import limits
from gaitopt.cli import options
from gaitopt.cli.argtypes import EXIT_INTERRUPTED, fail, ranged
from gaitopt.cli.options import DEFAULT_DB
from gaitopt.experiments import config as cfg
from gaitopt.experiments.engine import ReplayError
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.records import TrialRecord
from gaitopt.experiments.store import Store, StoreError
from gaitopt.lab import journal
from gaitopt.lab.driver import DriverError, load_driver
from gaitopt.lab.measurement import Measurement, RecordError, TrackedTrial, check_measurement
from gaitopt.lab.request import TrialRequest, retire_request_file, write_json
from gaitopt.lab.runner import run_unattended
from gaitopt.lab.session import (
    LabSettings,
    Progress,
    Session,
    SessionError,
    check_run_name,
    check_startable,
)
from gaitopt.lab.track import TrackError, read_csv
from gaitopt.numbering import shown
from gaitopt.outputs import OutputError, check_file
from gaitopt.terminal import counted

DEFAULT_CONFIG = "real"
EXIT_DRIVER_FAILED = 1

_EXPECTED = (
    cfg.ConfigError,
    StoreError,
    ReplayError,
    SessionError,
    RecordError,
    TrackError,
    DriverError,
    OutputError,
)


def _guarded(command: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    def run(args: argparse.Namespace) -> int:
        try:
            check_run_name(args.name)
            return command(args)
        except _EXPECTED as exc:
            return fail(str(exc))
        except sqlite3.DatabaseError as exc:  # damage quick_check did not see
            return fail(f"{args.db}: damaged database ({exc}); left untouched")
        except BrokenPipeError:  # `gaitopt robot next jupp | head`: the step is committed
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            return 0
        except KeyboardInterrupt:
            print(
                "\ngaitopt: interrupted; every recorded trial is stored, the trial in "
                "progress is asked for again",
                file=sys.stderr,
            )
            return EXIT_INTERRUPTED

    return run


def _value(text: str, option: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise RecordError(f"{option}: {text!r} is not a number") from None


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``gaitopt robot`` and its subcommands to the ``gaitopt`` parser."""
    robot = subparsers.add_parser(
        "robot",
        help="optimise a real robot's gait: you (or a driver) run the trials",
        description="A run on a robot, one trial at a time: start, then next / record "
        "(or discard) until it is finished; status shows where it stands. The database "
        "file is the whole state: interrupt anything, move the file, carry on. "
        "See docs/real-robot.md.",
    )
    sub = robot.add_subparsers(dest="robot_command", required=True)

    def add(name: str, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("name", metavar="NAME", help="the run's name")
        options.add_db(p)
        return p

    p = add("start", "begin a run (again with the same settings: nothing happens)")
    p.add_argument(
        "--config",
        default=DEFAULT_CONFIG,
        help="configuration name or TOML file (default: real: the starred parameters, "
        "d_exp = 3 m, PGRL 2 from the hand-tuned gait)",
    )
    options.add_trials(p, "budget (default: 1000)")
    options.add_d_exp(p, None, note="3 m")
    options.add_seed(p, "seed of the optimiser", default=None)
    p.add_argument(
        "--heading-deg",
        type=ranged(limits.HEADING_DEG),
        default=0.0,
        help="direction of the straight walk in the tracker's frame, counter-clockwise "
        "from its +x axis (default: 0)",
    )
    p.set_defaults(func=start_command)

    p = add("next", "print the pending trial's parameters and write its JSON file")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="request file (default: next to --db, NAME.next.json)",
    )
    options.add_json(p, "the request file")
    p.set_defaults(func=next_command)

    p = add("record", "store the pending trial's result")
    p.add_argument("--distance", default=None, metavar="M", help="distance walked (m)")
    p.add_argument("--time", default=None, metavar="S", help="duration of the trial (s)")
    p.add_argument("--track", type=Path, default=None, help="tracker CSV: t, x, y rows (s, m)")
    p.add_argument("--fell", action="store_true", help="the robot fell before d_exp")
    _answer_options(p)
    p.set_defaults(func=record_command)

    p = add("discard", "drop the pending trial (not the gait's fault); it is asked again")
    p.add_argument("--why", required=True, help="the reason, kept in the log")
    _answer_options(p)
    p.set_defaults(func=discard_command)

    p = add(
        "void",
        "take back a recorded trial found wrong afterwards (a typing error): it is logged "
        "with the reason, the optimiser is rebuilt without it, and it is asked again",
    )
    p.add_argument(
        "--trial", type=ranged(limits.TRIALS), required=True, help="the recorded trial (from 1)"
    )
    p.add_argument("--why", required=True, help="the reason, kept in the log")
    p.add_argument(
        "--and-later",
        action="store_true",
        help="also void the trials chosen after it (they depend on its fitness)",
    )
    _answered_file_option(p)
    p.set_defaults(func=void_command)

    p = add("status", "progress, the best so far, and a plot of every trial (Fig. 5)")
    p.add_argument(
        "--plot", type=Path, default=None, help="PNG to write (default: next to --db, NAME.png)"
    )
    p.add_argument("--no-plot", action="store_true", help="write no plot")
    options.add_json(p, "the progress")
    p.set_defaults(func=status_command)

    p = add("run", "program mode: a driver runs the trials, unattended")
    p.add_argument(
        "--driver",
        required=True,
        help="sim (the simulated robot), standin (a simulated robot unlike the model, "
        "measured as a real one) or MODULE:CLASS (your driver)",
    )
    p.add_argument(
        "--max-trials",
        type=ranged(limits.TRIALS),
        default=None,
        help="stop after this many trials",
    )
    p.add_argument("--quiet", action="store_true", help="no line per trial")
    p.set_defaults(func=run_command)

    p = add(
        "serve",
        "serve the run over HTTP and JSON: robots fetch gaits and post results, the "
        "operator page is at / (needs the [field] extra)",
    )
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default: 127.0.0.1)")
    p.add_argument("--port", type=int, default=8000, help="port (default: 8000; 0: any free one)")
    p.add_argument(
        "--token",
        default=os.environ.get("GAITOPT_FIELD_TOKEN"),
        help="every API call must carry Authorization: Bearer TOKEN (default: "
        "$GAITOPT_FIELD_TOKEN); needed for a --host other than the loopback",
    )
    p.set_defaults(func=serve_command)


def _answer_options(p: argparse.ArgumentParser) -> None:
    """``--trial N`` and ``--out FILE`` of the commands that answer the pending trial."""
    p.add_argument(
        "--trial",
        type=ranged(limits.TRIALS),
        default=None,
        help="refuse unless this trial is pending",
    )
    _answered_file_option(p)


def _answered_file_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="the request file next wrote (default: next to --db, NAME.next.json): "
        "removed once answered",
    )


# --- commands ----------------------------------------------------------------------------


def _beside_db(args: argparse.Namespace, suffix: str) -> Path:
    return args.db.with_name(f"{args.name}{suffix}")


def _open(args: argparse.Namespace, **kwargs: bool) -> Store:
    """The store of ``--db``, the lab's tables checked too (a damage is found before a walk).

    A missing database is named first, before any other file the command would use.
    """
    if not args.db.exists() and (kwargs.get("read_only") or not kwargs.get("create", True)):
        given = "" if args.db != DEFAULT_DB else " (the default; was --db forgotten?)"
        raise StoreError(
            f"{args.db}: no such database{given}; gaitopt robot start {args.name} begins a run"
        )
    return open_store(args.db, tables=journal.SCHEMA, **kwargs)


@_guarded
def start_command(args: argparse.Namespace) -> int:
    group = cfg.resolve(args.config)
    if len(group.configurations) != 1:
        names = ", ".join(c.name for c in group.configurations)
        raise cfg.ConfigError(f"{group.name!r} holds several configurations; pick one: {names}")
    config = group.configurations[0].with_overrides(budget_trials=args.trials, seed=args.seed)
    if args.d_exp is not None:
        config = dataclasses.replace(
            config, trial=dataclasses.replace(config.trial, d_exp_m=args.d_exp)
        )
    lab = LabSettings(args.heading_deg)
    check_startable(args.name, config, lab)  # before a database is created
    with _open(args) as store:
        Session.check_start(store, args.name, config, lab)  # before the lock file is made
        with store.exclusive():
            session, created = Session.start(store, args.name, config, lab)
            progress = session.progress()
    verb = "started" if created else "exists (same settings)"
    print(
        f"run {args.name!r} {verb} in {args.db}: {config.name}, {session.budget_trials} trials, "
        f"d_exp {session.d_exp_m:g} m, heading {session.lab.heading_deg:g} deg, "
        f"{counted(len(config.parameter_set), 'parameter')} searched; {progress.recorded} recorded"
    )
    print(f"next: gaitopt robot next {args.name}" + _db_option(args))
    return 0


@_guarded
def next_command(args: argparse.Namespace) -> int:
    with _open(args, create=False) as store:  # a missing --db is named first
        out = check_file(
            args.out or _beside_db(args, ".next.json"), option="--out", suffixes=(".json",)
        )  # before anything is stored, before the lock file is made
        with store.exclusive():
            session = Session.open(store, args.name)
            request = session.next()
            progress = session.progress() if request is None else None
    if request is None:
        assert progress is not None
        if args.json:
            print(json.dumps({"finished": True, "run": args.name, "recorded": progress.recorded}))
        else:
            print(f"run {args.name!r} is finished: {progress.recorded} trials recorded")
            print(_best_line(progress))
            print(_result_line(progress))
        return 0
    path = write_json(request, out)
    if args.json:
        print(json.dumps(request.as_json(), indent=2))
        return 0
    print(_request_text(request, path, _db_option(args)))
    return 0


@_guarded
def record_command(args: argparse.Namespace) -> int:
    result: Measurement | TrackedTrial
    if args.track is not None:
        if args.distance is not None or args.time is not None:
            return fail("give either --track FILE or --distance M --time S, not both")
        result = TrackedTrial(read_csv(args.track), args.fell)  # checked before the db opens
    else:
        if args.distance is None or args.time is None:
            return fail("give --distance M and --time S (or --track FILE)")
        result = Measurement(
            _value(args.distance, "--distance"), _value(args.time, "--time"), args.fell
        )
        check_measurement(result)  # negative, NaN, zero time: refused before the db opens
    with _open(args, create=False) as store, store.exclusive():
        session = Session.open(store, args.name)
        record = session.record(result, trial=args.trial)
        progress = session.progress()
        _retire_request_file(args, session)
    print(_record_line(record, progress))
    if progress.finished:
        print(f"run {args.name!r} is finished; gaitopt robot status {args.name}" + _db_option(args))
    return 0


@_guarded
def discard_command(args: argparse.Namespace) -> int:
    with _open(args, create=False) as store, store.exclusive():
        session = Session.open(store, args.name)
        pending = session.pending()
        attempt = session.discard(args.why, trial=args.trial)
        _retire_request_file(args, session)
    assert pending is not None
    print(
        f"trial {pending.trial} attempt {attempt} discarded ({' '.join(args.why.split())}); "
        f"gaitopt robot next {args.name}{_db_option(args)} asks for it again"
    )
    return 0


@_guarded
def void_command(args: argparse.Namespace) -> int:
    with _open(args, create=False) as store, store.exclusive():
        session = Session.open(store, args.name)
        voided = session.void(args.trial, args.why, and_later=args.and_later)
        pending = session.progress().pending
        _retire_request_file(args, session)
    listed = ", ".join(str(t) for t in voided)
    print(
        f"trial{'s' if len(voided) > 1 else ''} {listed} voided ({' '.join(args.why.split())}); "
        f"the optimiser is rebuilt without {'them' if len(voided) > 1 else 'it'}; "
        f"gaitopt robot next {args.name}{_db_option(args)} asks for trial {pending}"
    )
    return 0


@_guarded
def status_command(args: argparse.Namespace) -> int:
    plot_path: Path | None = None
    plot_note = ""
    plot_to = None
    if args.plot is not None and not args.no_plot:
        plot_to = check_file(args.plot, option="--plot", suffixes=(".png",))
    elif not args.no_plot:
        try:
            plot_to = check_file(_beside_db(args, ".png"), option="plot", suffixes=(".png",))
        except OutputError as exc:  # a folder the user may only read: status without plot
            plot_note = f"no plot: {exc} (give --plot FILE.png)"
    with _open(args, read_only=True) as store:
        session = Session.open(store, args.name)
        progress = session.progress()
        if plot_to is not None:
            from gaitopt.report.robot_plot import PlotUnavailable, plot_run

            try:
                plot_path = plot_run(store, args.name, plot_to)
            except PlotUnavailable as exc:
                plot_note = str(exc)
    if args.json:
        out = progress.as_json()
        out["plot"] = None if plot_path is None else str(plot_path)
        print(json.dumps(out, indent=2))
        return 0
    print(_status_text(progress))
    if plot_path is not None:
        print(f"plot: {plot_path}")
    elif plot_note:
        print(plot_note)
    return 0


@_guarded
def run_command(args: argparse.Namespace) -> int:
    with _open(args, create=False) as store, store.exclusive():
        session = Session.open(store, args.name)
        worker, driver = load_driver(
            args.driver,
            trial=session.config.trial,
            space=session.space,
        )
        quiet = args.quiet

        def trial_done(record: TrialRecord) -> None:
            if not quiet:
                print(_record_line(record, None), flush=True)

        def discarded(trial: int, why: str) -> None:
            if not quiet:
                print(f"trial {trial} discarded: {why}", flush=True)

        try:
            n = run_unattended(
                session,
                driver,
                worker=worker,
                max_trials=args.max_trials,
                on_trial=trial_done,
                on_discard=discarded,
            )
        except _EXPECTED + (KeyboardInterrupt,):
            raise
        except Exception as exc:  # the user's driver failed: show where
            print(f"gaitopt: error: the driver failed: {exc!r}", file=sys.stderr)
            traceback.print_exc(file=sys.stderr)
            print(
                "gaitopt: the trials before it are stored and this one is still pending; "
                "fix the cause and run the same command again",
                file=sys.stderr,
            )
            return EXIT_DRIVER_FAILED
        progress = session.progress()
    print(f"{n} trials recorded now; {progress.recorded}/{progress.budget_trials} in all")
    print(_best_line(progress))
    print(_result_line(progress))
    return 0


@_guarded
def serve_command(args: argparse.Namespace) -> int:
    from gaitopt.lab.serve import FieldUnavailable, ServeError, ServeSettings, serve

    settings = ServeSettings(
        args.db, args.name, args.host, args.port, args.token, _beside_db(args, ".next.json")
    )

    def ready(url: str) -> None:
        print(
            f"serving run {args.name!r} of {args.db} at {url} (the operator page; the API "
            "under /api/); Ctrl-C stops it",
            flush=True,
        )

    try:
        serve(settings, on_ready=ready)
    except (ServeError, FieldUnavailable) as exc:
        return fail(str(exc))
    except KeyboardInterrupt:  # Ctrl-C: uvicorn has closed down, every answer was committed
        pass
    print("stopped; every recorded trial is stored", flush=True)
    return 0


def _retire_request_file(args: argparse.Namespace, session: Session) -> None:
    """Remove the request file once it is answered: nothing watching it walks it twice."""
    pending = session.pending()
    retire_request_file(
        args.out or _beside_db(args, ".next.json"),
        args.name,
        None if pending is None else (pending.trial, pending.attempt),
    )


# --- printing ---------------------------------------------------------------------------


def _db_option(args: argparse.Namespace) -> str:
    return "" if args.db == DEFAULT_DB else f" --db {args.db}"


def _request_text(request: TrialRequest, path: Path, db_option: str = "") -> str:
    again = f" (attempt {request.attempt})" if request.attempt > 1 else ""
    lines = [
        f"trial {request.trial} of {request.budget_trials}{again}: walk {request.d_exp_m:g} m "
        f"along heading {request.heading_deg:g} deg with these parameters:",
    ]
    searched = set(request.searched)
    units = request.units()
    for name, value in request.params.as_dict().items():
        low, high = request.value_range(name)
        mark = "  searched" if name in searched else ""
        lines.append(
            f"  {name:18s} {value:10.5f} {units[name]:4s} in [{low:.4g}, {high:.4g}]{mark}"
        )
    lines.append(f"written to {path}")
    lines.append(
        f"then: gaitopt robot record {request.run}{db_option} --distance M --time S [--fell]  "
        f"(or --track FILE.csv; or discard --why TEXT)"
    )
    return "\n".join(lines)


def _record_line(record: TrialRecord, progress: Progress | None) -> str:
    o = record.outcome
    index = shown(record.trial_index or 0)
    of = "" if progress is None else f"/{progress.budget_trials}"
    return (
        f"trial {index}{of} recorded: {o['distance_m']:.3f} m in {o['time_s']:.2f} s, "
        f"{o['reason']}, fitness {o['fitness']:.3f}"
    )


def _best_line(progress: Progress) -> str:
    b = progress.best
    if b is None:
        return "best: no trial yet"
    return (
        f"best trial: {b.trial}, fitness {b.fitness:.3f} ({b.distance_m:.3f} m in {b.time_s:.2f} s)"
    )


def _result_line(progress: Progress) -> str:
    """The optimiser's recommendation, the run's result (the best trial is only the
    luckiest one), and where its parameters are."""
    return (
        "current policy: "
        + _policy_estimate(progress)
        + f" (its parameters: gaitopt robot status {progress.run})"
    )


def _policy_estimate(progress: Progress) -> str:
    """The recommendation's estimate, with its standard error where the optimiser gives one."""
    mean, se, n = progress.policy_mean_fitness, progress.policy_std_error, progress.policy_samples
    if mean is None:
        return f"not yet evaluated over {n} trials"
    if se is None:
        return f"mean fitness {mean:.3f} over {n} trials"
    if se == 0.0:  # no spread seen yet (one trial, or one walk): not a certainty
        return f"estimated fitness {mean:.3f} over {n} trials (standard error not known yet)"
    return f"estimated fitness {mean:.3f} +/- {se:.3f} (standard error) over {n} trials"


def _status_text(progress: Progress) -> str:
    if progress.finished:
        state = "finished"
    elif progress.pending_issued:
        state = f"trial {progress.pending} issued, waiting for its record"
    else:
        state = f"trial {progress.pending} next (not yet issued)"
    lines = [
        f"run {progress.run!r} ({progress.configuration}, d_exp {progress.d_exp_m:g} m, "
        f"heading {progress.heading_deg:g} deg)",
        f"trials: {progress.recorded}/{progress.budget_trials} recorded, "
        f"{progress.discarded} discarded"
        + (f", {progress.voided} voided" if progress.voided else "")
        + f"; {state}",
        _best_line(progress),
        "current policy: " + _policy_estimate(progress),
    ]
    if progress.stage is not None and not progress.finished:
        lines.insert(3, f"optimiser: {progress.stage}")
    for name, value in progress.policy_params.items():
        lines.append(f"  {name:18s} {value:10.5f} {progress.policy_units[name]}")
    return "\n".join(lines)
