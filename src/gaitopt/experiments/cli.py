"""Command-line wiring of the experiment engine: optimize, experiment, status, export,
import, reevaluate.

Argument parsing and printing only; the work is in the library. Every expected
failure (unknown configuration, unreadable TOML, a database of another schema
version, a scheduler that does not answer, ...) prints one line and exits 2,
before the database is touched.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sqlite3
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from gaitopt import limits
from gaitopt.argtypes import fail, physics_steps_per_tick, ranged
from gaitopt.argtypes import seed as seed_type
from gaitopt.experiments import archive, reevaluate, status
from gaitopt.experiments import config as cfg
from gaitopt.experiments.engine import (
    Engine,
    ReplayError,
    RunPlan,
    TrialError,
    check_optimizer,
    resolved_settings,
)
from gaitopt.experiments.executors import ExecutorError, make_executor
from gaitopt.experiments.export import FORMATS, ExportError, export
from gaitopt.experiments.objectives import base_gait, make_objective
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.progress import ProgressBar
from gaitopt.experiments.protocol import Summary
from gaitopt.experiments.results import run_result
from gaitopt.experiments.store import StoreError
from gaitopt.numbering import shown
from gaitopt.outputs import OutputError, check_file
from gaitopt.params import PARAMETER_BY_NAME, GaitParams
from gaitopt.terminal import count_printer, counted, step_printer

DEFAULT_DB = Path("runs") / "gaitopt.sqlite"
DEFAULT_CONFIG = "pgrl2"
"""``gaitopt optimize`` with no option: PGRL 2 on P1 from the hand-tuned gait."""

EXIT_TRIAL_FAILED = 1

OPTIMIZE_DESCRIPTION = f"""One episode of one optimiser.

On the simulated robot: a configuration (default {DEFAULT_CONFIG}: PGRL 2 on P1 from the
hand-tuned gait), stored in --db and resumed by running the same command again;
ends with the best parameters in physical units.

    gaitopt optimize [--config NAME|FILE] [--trials N] [--seed S] [--db PATH]
                     [--workers W | --scheduler ADDRESS] [--json]

On a synthetic problem (nothing stored):

    gaitopt optimize --problem cliff --dim 8 --method pgrl --preset pgrl2 \\
        --trials 1000 --seed 0 --json

Bad input gives one line on stderr and exit code 2.
"""
EXIT_INTERRUPTED = 130

_EXPECTED = (
    cfg.ConfigError,
    StoreError,
    ExecutorError,
    ExportError,
    ReplayError,
    OutputError,
    archive.ArchiveError,
    reevaluate.ReevaluateError,
)

EXPORT_FORMATS = (*FORMATS, "archive")


def _guarded(command: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """Turn expected errors into one line and exit 2, Ctrl-C into exit 130."""

    def run(args: argparse.Namespace) -> int:
        try:
            return command(args)
        except _EXPECTED as exc:
            return fail(str(exc))
        except sqlite3.DatabaseError as exc:  # damage quick_check did not see
            return fail(f"{getattr(args, 'db', '')}: damaged database ({exc}); left untouched")
        except TrialError as exc:
            print(f"gaitopt: error: {exc}", file=sys.stderr)
            print(exc.detail.rstrip(), file=sys.stderr)
            print(
                "gaitopt: the trials before it are stored; fix the cause and run the same "
                "command again to resume",
                file=sys.stderr,
            )
            return EXIT_TRIAL_FAILED
        except KeyboardInterrupt:
            print(
                "\ngaitopt: interrupted; every finished trial is stored, "
                "run the same command again to resume",
                file=sys.stderr,
            )
            return EXIT_INTERRUPTED

    return run


def _add_workers_or_scheduler(parser: argparse.ArgumentParser) -> None:
    """``--workers W`` or ``--scheduler ADDRESS``, not both."""
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=ranged(limits.WORKERS),
        default=None,
        help="local worker processes (default: every core; 1 = in this process)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run the trials on a Dask distributed scheduler, e.g. tcp://host:8786",
    )


def _add_execution(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--db", type=Path, default=DEFAULT_DB, help=f"SQLite database (default: {DEFAULT_DB})"
    )
    _add_workers_or_scheduler(parser)
    parser.add_argument(
        "--seed",
        type=seed_type,
        default=None,
        help="experiment seed every trial seed derives from (default: the file's, 0)",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    _add_physics(parser)


def _add_physics(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--physics-steps-per-tick",
        type=physics_steps_per_tick,
        default=None,
        metavar="N",
        help="the simulation's model: MuJoCo steps per 83 Hz tick (default: the "
        "configuration's, 3 = 4.016 ms; 6 = the 2.008 ms model of older runs); "
        "another value is another run",
    )


def extend_optimize(parser: argparse.ArgumentParser) -> None:
    """Give the synthetic ``optimize`` parser (``gaitopt.optim.cli``) the robot path.

    ``gaitopt optimize --problem NAME ...`` stays the synthetic command;
    without ``--problem`` it runs one episode of a configuration (``--config``,
    default PGRL 2 on P1 from the hand-tuned gait) on the simulated robot.
    ``--trials`` and ``--seed`` then default to the configuration's.
    """
    synthetic_defaults = {k: parser.get_default(k) for k in ("trials", "seed", "method", "dim")}
    parser.description = OPTIMIZE_DESCRIPTION
    parser.add_argument(
        "--config",
        default=None,
        metavar="NAME",
        help=f"configuration name or TOML file (default: {DEFAULT_CONFIG})",
    )
    parser.add_argument(
        "--db",
        type=Path,
        default=DEFAULT_DB,
        help=f"SQLite database of --config runs (default: {DEFAULT_DB})",
    )
    _add_workers_or_scheduler(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    _add_physics(parser)
    parser.set_defaults(trials=None, seed=None, method=None, dim=None)

    def dispatch(args: argparse.Namespace) -> int:
        if args.problem is not None or args.list:
            if args.config is not None:
                return fail("--config and --problem exclude each other")
            for key, value in synthetic_defaults.items():
                if getattr(args, key) is None:
                    setattr(args, key, value)
            from gaitopt.optim import cli as optim_cli

            return optim_cli.cmd_optimize(args)
        given = [f"--{k}" for k in ("method", "dim") if getattr(args, k) is not None]
        given += ["--set"] if getattr(args, "settings", None) else []
        preset = getattr(args, "preset", None)
        given += ["--preset"] if preset is not None else []
        if given:
            return fail(
                f"{', '.join(given)} apply to --problem; a configuration sets its "
                "optimizer in its TOML file (copy one: gaitopt configs)"
            )
        return optimize_command(args)

    parser.set_defaults(func=dispatch)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add experiment, status, export and configs to the ``gaitopt`` parser.

    ``optimize`` belongs to ``gaitopt.optim.cli``; :func:`extend_optimize` adds
    the configuration path to it.
    """
    p = subparsers.add_parser(
        "experiment",
        help="the paper's protocol for a figure or a configuration",
        description="The protocol of Sec. VIII per configuration: E episodes (independent "
        "searches of --trials trials each), then the K best individuals of each episode, "
        "each re-evaluated R times with fresh seeds; the E*K*R values are the "
        "configuration's distribution. Ends with a summary table. NAME: a figure (fig2, "
        "fig3, params), a configuration (pgrl2, real-robot, ...) or a TOML file. Running "
        "it again resumes it.",
    )
    p.add_argument(
        "name",
        metavar="NAME",
        help="a figure (fig2, fig3, params), a configuration (gaitopt configs) or a TOML file",
    )
    p.add_argument(
        "--episodes",
        type=ranged(limits.EPISODES),
        default=None,
        help="E, independent searches per configuration (default: the file's, 10)",
    )
    p.add_argument(
        "--trials",
        type=ranged(limits.TRIALS),
        default=None,
        help="trials per episode (default: the file's, 1000)",
    )
    p.add_argument(
        "--top",
        type=ranged(limits.TOP_K),
        default=None,
        help="K, best individuals taken from each episode (default: 10)",
    )
    p.add_argument(
        "--reevals",
        type=ranged(limits.REEVALS),
        default=None,
        help="R, re-evaluations of each of them with fresh seeds (default: 10)",
    )
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="print the estimated time (from calibration trials), in all and left after "
        "the trials --db already holds, and stop: nothing is run on workers, nothing is "
        "written",
    )
    _add_execution(p)
    p.set_defaults(func=experiment_command)

    p = subparsers.add_parser(
        "status",
        help="what a database holds and what would resume",
        description="Every run in --db: episodes done / planned, search trials and "
        "re-evaluations stored / planned, the best single search trial, and its state: "
        "finished, running (pid N: another process holds the database), waiting (a run "
        "without trials while it does), would resume. A run of gaitopt optimize plans no "
        "re-evaluations.",
    )
    p.add_argument(
        "--db", type=Path, default=DEFAULT_DB, help=f"SQLite database (default: {DEFAULT_DB})"
    )
    p.add_argument("--json", action="store_true", help="print the runs as JSON on stdout")
    p.set_defaults(func=status_command)

    p = subparsers.add_parser(
        "export",
        help="trials to CSV or Parquet, or runs to an archive that gaitopt import reads back",
        description="csv, parquet: one row per trial, for your own analysis (columns: "
        "docs/experiments.md, Export; episodes, trials, individuals and repetitions "
        f"numbered from 1). archive (--out NAME{archive.SUFFIX}): every stored row of the "
        "runs, compressed, from which gaitopt import rebuilds the store and gaitopt "
        "experiment resumes bit for bit.",
    )
    p.add_argument(
        "--db", type=Path, default=DEFAULT_DB, help=f"SQLite database (default: {DEFAULT_DB})"
    )
    p.add_argument(
        "--format",
        choices=EXPORT_FORMATS,
        default=None,
        help=f"csv, parquet or archive (default: from the suffix of --out; {archive.SUFFIX} "
        "is an archive)",
    )
    p.add_argument(
        "--out",
        type=Path,
        required=True,
        help=f"file to write (.csv, .parquet or {archive.SUFFIX})",
    )
    p.add_argument(
        "--run",
        action="append",
        default=None,
        metavar="NAME",
        help="only this run (as gaitopt status names it); repeatable",
    )
    p.add_argument(
        "--group",
        action="append",
        default=None,
        metavar="NAME",
        help="only the runs of this group or configuration (fig2, pgrl2, a TOML file), "
        "whatever their overrides; repeatable",
    )
    p.set_defaults(func=export_command)

    p = subparsers.add_parser(
        "import",
        help="read an archive (gaitopt export) back into a database",
        description="Adds the archive's runs to --db (created if missing). A run the "
        "database already holds with exactly the same rows is left as it is; one it holds "
        "with anything else is refused, and then nothing is imported.",
    )
    p.add_argument("file", type=Path, metavar="FILE", help=f"an archive ({archive.SUFFIX})")
    p.add_argument(
        "--db",
        type=Path,
        default=DEFAULT_DB,
        help=f"SQLite database to import into (default: {DEFAULT_DB})",
    )
    p.set_defaults(func=import_command)

    p = subparsers.add_parser(
        "reevaluate",
        help="re-evaluate each episode's recommendation, and the K best at an earlier budget",
        description="After a run: for every finished episode and every n of --at, the "
        "optimiser's recommendation after its first n trials (rebuilt by replaying the "
        "stored trials; at the budget it must be the stored one) and, for n below the "
        "budget, the K best (by mean fitness) of its first n trials, each re-evaluated R "
        "times with fresh seeds of their own. At the budget the K best are the protocol's "
        "own, already re-evaluated, and only reported. Stored in --db (table "
        "extra_reevals); running it again resumes it. Ends with a table per run: kind, n, "
        "episodes, median and quartiles. Hand-tuned references and robot runs are left out.",
    )
    p.add_argument(
        "--db", type=Path, default=DEFAULT_DB, help=f"SQLite database (default: {DEFAULT_DB})"
    )
    p.add_argument(
        "--run",
        action="append",
        default=None,
        metavar="NAME",
        help="this run (as gaitopt status names it); repeatable",
    )
    p.add_argument(
        "--group",
        action="append",
        default=None,
        metavar="NAME",
        help="the runs of this group or configuration (fig3, pgrl2, a TOML file); repeatable",
    )
    p.add_argument(
        "--at",
        nargs="+",
        type=ranged(limits.TRIALS),
        default=None,
        metavar="N",
        help="budgets n to read off, each at most the run's trials per episode "
        "(default: that budget only), e.g. --at 200 1000",
    )
    p.add_argument(
        "--reevals",
        type=ranged(limits.REEVALS),
        default=None,
        help="R, re-evaluations of each chosen vector (default: the run's R)",
    )
    _add_workers_or_scheduler(p)
    p.add_argument("--json", action="store_true", help="print the table as JSON on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=reevaluate_command)

    p = subparsers.add_parser("configs", help="list the shipped configurations")
    p.set_defaults(func=configs_command)


# --- commands ----------------------------------------------------------------------------


def _plans(
    group: cfg.Group, args: argparse.Namespace, *, search_only: bool, overrides: dict[str, Any]
) -> list[RunPlan]:
    plans = []
    for reference in group.configurations:
        config = reference.with_overrides(**overrides)
        objective = make_objective(config)
        plans.append(
            RunPlan(
                cfg.run_name(config, reference),
                config,
                group.source,
                objective,
                search_only=search_only,
            )
        )
    checked = []
    for plan in plans:  # everything checked before anything runs or is written
        plan.objective.check()
        check_optimizer(plan.config)
        resolved = resolved_settings(plan.config)
        checked.append(dataclasses.replace(plan, resolved_settings=resolved))
    return checked


def _execute(plans: list[RunPlan], args: argparse.Namespace, label: str) -> None:
    executor = make_executor(workers=args.workers, scheduler=args.scheduler)
    try:
        store = open_store(args.db)
    except StoreError:
        executor.close()
        raise
    progress = None if args.quiet else ProgressBar(label)
    with store:
        try:
            with store.exclusive():
                Engine(store, executor, plans, listener=progress).run()
        finally:
            executor.close()
            if progress is not None:
                progress.finish()


@_guarded
def optimize_command(args: argparse.Namespace) -> int:
    """``gaitopt optimize --config NAME``: one episode, then the best parameters."""
    group = cfg.resolve(DEFAULT_CONFIG if args.config is None else args.config)
    if len(group.configurations) != 1:
        names = ", ".join(c.name for c in group.configurations)
        raise cfg.ConfigError(f"{group.name!r} holds several configurations; pick one: {names}")
    overrides = {
        "budget_trials": args.trials,
        "seed": args.seed,
        "episodes": 1,
        "physics_steps_per_tick": args.physics_steps_per_tick,
    }
    [plan] = _plans(group, args, search_only=True, overrides=overrides)
    if plan.config.is_reference:
        raise cfg.ConfigError(f"{plan.config.name!r} runs no search; use gaitopt experiment")
    _execute([plan], args, plan.run)
    with open_store(args.db) as store:
        best = store.episode_best(plan.run, 0)
        search = store.search_trials(plan.run, 0)
    assert best is not None
    trials = len(search)
    x, mean, samples = best
    params = plan.objective.physical(x)
    top = max(search.values(), key=lambda r: (r.fitness, -(r.trial_index or 0)), default=None)
    start = _start_gait(plan)
    below = start is not None and mean is not None and mean < start[0]
    if args.json:
        print(
            json.dumps(
                {
                    "run": plan.run,
                    "db": str(args.db),
                    "trials": trials,
                    "best": {"x": x, "mean_fitness": mean, "samples": samples, "params": params},
                    "best_trial": None
                    if top is None
                    else {"trial": shown(top.trial_index or 0), "fitness": top.fitness},
                    "start": None
                    if start is None
                    else {"mean_fitness": start[0], "samples": start[1]},
                    "below_start": below,
                },
                indent=2,
            )
        )
        return 0
    print(f"run {plan.run!r}, episode {shown(0)}: {trials} trials in {args.db}")
    what, column = ("vector", "") if params is None else ("gait", " (the table's start column)")
    mean_text = "n/a" if mean is None else f"{mean:.3f}"
    print(
        f"recommended {what} (the result): mean fitness {mean_text} over its {samples} trials; "
        f"its {'values' if params is None else 'parameters'} below"
    )
    if top is not None:
        print(
            f"best single trial: {top.fitness:.3f} (trial {shown(top.trial_index or 0)}, the "
            f"progress line's 'best trial'): one trial; a {what}'s worth is its mean"
        )
    if start is None:
        print(f"start {what}: none to compare with")
    else:
        print(
            f"start {what}{column}: mean fitness {start[0]:.3f} over {start[1]} trials with "
            "seeds of their own (run now to compare, not stored)"
        )
    if below:
        assert start is not None and mean is not None
        print(
            f"warning: the recommended {what} scores below the start {what} ({mean:.3f} < "
            f"{start[0]:.3f}): {trials} trials were too few for {plan.config.name} to improve "
            f"on it; keep the start {what}, or give more --trials"
        )
    if params is None:
        print("x = " + ", ".join(f"{v:.4f}" for v in x))
    else:
        print(_params_table(params, plan.config.parameter_set, base_gait(plan.config)))
    return 0


START_TRIALS = 3
"""Trials of the start gait ``gaitopt optimize`` runs to compare its result with."""


def _start_gait(plan: RunPlan) -> tuple[float, int] | None:
    """The start gait's mean fitness over :data:`START_TRIALS` trials (seeds of their
    own stream, so the same every time; not stored), and their number.

    The start gait is the parameter table's ``start`` column: the hand-tuned gait (a
    declared space's defaults), also for an optimiser that starts at random (PSO's
    swarm); None where there is none.
    """
    from gaitopt.experiments import seeds
    from gaitopt.experiments.objectives import start_vector

    config = plan.config
    start = "defaults" if config.space is not None else "hand-tuned"
    x0 = start_vector(dataclasses.replace(config, start=start))
    if x0 is None:
        return None
    values = [
        float(
            plan.objective(x0, seeds.start_seed(plan.config.seed, plan.config.name, r))["fitness"]
        )
        for r in range(START_TRIALS)
    ]
    return sum(values) / len(values), len(values)


@_guarded
def experiment_command(args: argparse.Namespace) -> int:
    """``gaitopt experiment NAME``: the protocol, then the summary table."""
    group = cfg.resolve(args.name)
    overrides = {
        "budget_trials": args.trials,
        "episodes": args.episodes,
        "top_k": args.top,
        "reevals": args.reevals,
        "seed": args.seed,
        "physics_steps_per_tick": args.physics_steps_per_tick,
    }
    plans = _plans(group, args, search_only=False, overrides=overrides)
    if args.dry_run:
        return _dry_run(group, plans, args)
    _execute(plans, args, group.name)
    with open_store(args.db) as store:
        results = [run_result(store, p.run) for p in plans]
        best_trial = {i.name: i.best_search_fitness for i in store.runs()}
    if args.json:
        print(
            json.dumps(
                {
                    "experiment": group.name,
                    "db": str(args.db),
                    "runs": [r.as_dict() for r in results],
                },
                indent=2,
            )
        )
        return 0
    print(f"{group.name}: {group.description}".rstrip(": "))
    print(summary_table([(r.run, r.summary, best_trial.get(r.run), r.best_mean) for r in results]))
    print(SUMMARY_NOTE)
    return 0


def _dry_run(group: cfg.Group, plans: list[RunPlan], args: argparse.Namespace) -> int:
    """Estimate the experiment's time, in all and left, from calibration trials; write nothing.

    An existing database is opened read-only: the trials it holds are subtracted, and
    a run it holds with another configuration is refused as the run would refuse it.
    """
    import os

    from gaitopt.experiments import estimate, schedule

    stored = _stored_trials(plans, args.db)

    calibrating = count_printer("calibrating")

    quiet = args.quiet or args.json
    estimates = estimate.estimate_plans(
        plans, stored=stored, progress=None if quiet else calibrating
    )
    workers = args.workers or os.cpu_count() or 1
    machine = schedule.this_machine(workers)
    chains = [
        chain
        for plan, e in zip(plans, estimates, strict=True)
        for chain in schedule.plan_chains(plan, e.trial_s)
    ]
    wall = schedule.wall_range(chains, machine)
    core_s = sum(e.core_s for e in estimates)
    left_part = sum(e.left_core_s for e in estimates) / core_s if core_s > 0 else 0.0
    if args.json:
        print(
            json.dumps(
                {
                    "experiment": group.name,
                    "dry_run": True,
                    "db": str(args.db),
                    "db_exists": stored is not None,
                    "workers": workers,
                    "runs": [
                        {
                            "run": e.run,
                            "trials": e.trials,
                            "stored": e.stored,
                            "left": e.left,
                            "trial_s": e.trial_s,
                            "sim_s": e.sim_s,
                            "core_s": e.core_s,
                            "left_core_s": e.left_core_s,
                        }
                        for e in estimates
                    ],
                    "core_s": core_s,
                    "left_core_s": sum(e.left_core_s for e in estimates),
                    "wall_s": {"low": wall.quiet_s, "high": wall.loaded_s},
                    "left_wall_s": {
                        "low": wall.quiet_s * left_part,
                        "high": wall.loaded_s * left_part,
                    },
                    "assumed": {
                        "cores": machine.cores,
                        "parallel_trials": machine.parallel,
                        "load": machine.load,
                        "core_share": machine.share,
                        "cpu_efficiency_side_by_side": machine.side_by_side,
                        "batch_busy": wall.busy,
                        "start_s": schedule.START_S,
                        "driver_s_per_trial": schedule.DRIVER_S_PER_TRIAL,
                    },
                },
                indent=2,
            )
        )
        return 0
    held = "no database yet" if stored is None else f"{sum(stored)} trials stored"
    print(f"{group.name}: dry run, nothing started ({args.db}: {held})")
    print(estimate.format_estimate(estimates, machine, wall))
    for line in _extension_notes(plans, args.db):
        print(line)
    if args.scheduler is not None:
        print("on a Dask cluster: divide the core-hours by its number of worker threads")
    return 0


def _extension_notes(plans: list[RunPlan], db: Path) -> list[str]:
    """A line for each stored run the experiment would extend: more episodes than
    ``gaitopt status`` shows it planning, or re-evaluations for a run of ``gaitopt
    optimize`` (which plans none). Reads ``db`` read-only; none without a database."""
    if not db.exists():
        return []
    with open_store(db, read_only=True) as store:
        infos = {info.name: info for info in store.runs()}
    notes = []
    for plan in plans:
        info = infos.get(plan.run)
        episodes = plan.config.protocol.episodes
        if info is None or (episodes <= info.episodes_planned and not info.search_only):
            continue
        made = " (made by gaitopt optimize: no re-evaluations)" if info.search_only else ""
        more = max(0, episodes - info.episodes_planned)
        notes.append(
            f"note: run {plan.run!r} plans {counted(info.episodes_planned, 'episode')} in "
            f"{db}{made}; this experiment extends it to {episodes} ({more} more) and "
            "re-evaluates the best of each, as counted above"
        )
    return notes


def _stored_trials(plans: list[RunPlan], db: Path) -> list[int] | None:
    """Per plan, its trials already in ``db``, read-only; None: there is no database.

    A run stored with another configuration raises StoreError, as ``Engine.register``.
    """
    from gaitopt.experiments import estimate

    if not db.exists():
        return None
    with open_store(db, read_only=True) as store:
        for plan in plans:
            store.check_run(plan.run, plan.identity(), plan.identity_hash())
        return [estimate.stored_trials(store, plan) for plan in plans]


@_guarded
def status_command(args: argparse.Namespace) -> int:
    """``gaitopt status``: runs, episodes, trials, and what would resume."""
    with open_store(args.db, read_only=True) as store:
        holder = store.lock_holder()
        rows = [status.status_row(info, holder) for info in store.runs()]
        times = store.recent_trial_times(status.RATE_WINDOW_S) if holder is not None else []
    pace = status.running_pace(rows, times)
    if args.json:
        print(json.dumps({"db": str(args.db), "runs": rows, "pace": pace}, indent=2))
        return 0
    if not rows:
        print(f"{args.db}: no runs")
        return 0
    print(f"{args.db}:")
    print(status.status_table(rows))
    extra = [f"{r['run']} {r['extra_reevals']}" for r in rows if r["extra_reevals"]]
    if extra:
        print(f"extra re-evaluations (gaitopt reevaluate): {', '.join(extra)}")
    for r in rows:
        if r["trial_changes"]:
            print(f"trial of {r['run']}: {'; '.join(r['trial_changes'])}")
    if pace is not None:
        print(status.pace_line(pace))
    return 0


def _selected_runs(store: Any, args: argparse.Namespace) -> list[str] | None:
    """The runs ``--run`` and ``--group`` name (None: all); refuses names that match nothing."""
    if not args.run and not args.group:
        return None
    infos = store.runs()
    stored = {i.name for i in infos}
    chosen = set()
    for name in args.run or ():
        if name not in stored:
            raise StoreError(f"{args.db}: no run called {name!r} (see gaitopt status)")
        chosen.add(name)
    for name in args.group or ():
        members = {c.name for c in cfg.resolve(name).configurations}
        runs = {i.name for i in infos if i.configuration in members}
        if not runs:
            raise StoreError(f"{args.db}: no run of {name!r} stored")
        chosen |= runs
    return [i.name for i in infos if i.name in chosen]


@_guarded
def export_command(args: argparse.Namespace) -> int:
    """``gaitopt export --db PATH --out FILE [--format F] [--run R] [--group G]``."""
    fmt = args.format
    if fmt is None:
        fmt = (
            "archive"
            if args.out.name.lower().endswith(archive.SUFFIX)
            else args.out.suffix.lstrip(".").lower()
        )
    if fmt not in EXPORT_FORMATS:
        return fail(
            f"cannot tell the format from {str(args.out)!r}; give --format csv|parquet|archive "
            f"or name it *{archive.SUFFIX}"
        )
    suffix = Path(archive.SUFFIX).suffix if fmt == "archive" else f".{fmt}"
    out = check_file(args.out, option="--out", suffixes=(suffix,))
    step = step_printer("export")
    with open_store(args.db, read_only=True) as store, store.snapshot():
        # one snapshot: the table printed below is what was written, even while a run goes on
        runs = _selected_runs(store, args)
        count = len(store.runs()) if runs is None else len(runs)
        step(f"reading the {counted(count, 'run')} of {args.db}")
        if fmt == "archive":
            content = archive.collect(store, runs)
            n = content.trial_count()
            step(f"compressing {n} trials into {out}")
            size = archive.write(content, out)
            per_trial = f", {size / n:.0f} bytes per trial" if n else ""
            print(
                f"{counted(len(content.runs), 'run')}, {n} trials written to {out} "
                f"({size} bytes{per_trial})",
                file=sys.stderr,
            )
        else:
            n = export(store, out, fmt, runs)
            print(f"{n} trials written to {out}", file=sys.stderr)
        rows = [status.status_row(i) for i in store.runs() if runs is None or i.name in runs]
    if rows:
        print(status.status_table(rows))
    return 0


@_guarded
def import_command(args: argparse.Namespace) -> int:
    """``gaitopt import FILE --db PATH``: an archive's runs into a database."""
    step = step_printer("import")
    step(f"reading {args.file}")
    content = archive.read(args.file)
    with open_store(args.db) as store:
        step(f"checking and storing its {content.trial_count()} trials in {args.db}")
        with store.exclusive():
            done = archive.import_into(store, content, str(args.file))
        actions = {d.run: d.action for d in done}
        rows = [status.status_row(i) for i in store.runs() if i.name in actions]
    added = sum(d.action == "added" for d in done)
    print(
        f"{args.file}: {counted(added, 'run')} added, {len(done) - added} already in {args.db} "
        f"({content.trial_count()} trials in the archive)",
        file=sys.stderr,
    )
    if rows:
        print(status.status_table(rows, actions))
    return 0


def _reevaluation_targets(store: Any, args: argparse.Namespace) -> list[reevaluate.Target]:
    """The runs --run and --group name, rebuilt and checked (read only); notes on stderr."""
    if not args.run and not args.group:
        raise reevaluate.ReevaluateError("name the runs: --run NAME or --group NAME")
    infos = store.runs()
    if not infos:
        raise StoreError(f"{args.db}: no runs")
    names = _selected_runs(store, args) or []
    targets, notes = [], []
    for info in infos:
        if info.name not in names:
            continue
        t = reevaluate.target(store, info)
        if t is None:
            notes.append(reevaluate.left_out(info))
            continue
        notes += t.notes
        if t.episodes:
            targets.append(t)
        else:
            notes.append(f"run {t.run!r} has no finished episode")
    if not targets:
        raise reevaluate.ReevaluateError(f"{args.db}: nothing to re-evaluate: {'; '.join(notes)}")
    if not args.quiet:
        for note in notes:
            print(f"gaitopt: {note}", file=sys.stderr)
    return targets


@_guarded
def reevaluate_command(args: argparse.Namespace) -> int:
    """``gaitopt reevaluate --db DB (--run R | --group G) [--at N ...]``."""
    with open_store(args.db, read_only=True) as store:  # every check before a write
        targets = _reevaluation_targets(store, args)
        notes: list[str] | None = [] if args.group else None  # a group may mix budgets
        at = reevaluate.check_at(targets, args.at, notes=notes)
        targets = [t for t in targets if t.run in at]
        if not args.quiet:
            for note in notes or ():
                print(f"gaitopt: {note}", file=sys.stderr)
        planned = reevaluate.plan(store, targets, at, reevals=args.reevals)
    executor = make_executor(workers=args.workers, scheduler=args.scheduler)
    try:
        store = open_store(args.db, create=False)
    except StoreError:
        executor.close()
        raise
    progress = None if args.quiet else ProgressBar("reevaluate")
    with store:
        try:
            with store.exclusive():
                reevaluate.Reevaluator(
                    store, executor, targets, at, planned, reevals=args.reevals, listener=progress
                ).run()
        finally:
            executor.close()
            if progress is not None:
                progress.finish()
        rows = reevaluate.rows(store, targets, at)
    if args.json:
        print(json.dumps({"db": str(args.db), "rows": [r.as_dict() for r in rows]}, indent=2))
        return 0
    print(reevaluation_table(rows))
    print(REEVALUATION_NOTE)
    return 0


@_guarded
def configs_command(args: argparse.Namespace) -> int:
    """``gaitopt configs``: every shipped group and configuration."""
    for name, group in cfg.builtin_groups().items():
        print(f"{name}: {group.description}")
        for c in group.configurations:
            print(f"  {c.name:22s} {c.description}")
    return 0


# --- printing ---------------------------------------------------------------------------


SUMMARY_NOTE = (
    "n, median, q1, q3, notch: the E*K*R re-evaluations; best trial: the best single "
    "search trial (as in the progress line and gaitopt status); best ind. mean: the best "
    "individual's mean over its re-evaluations"
)


def summary_table(rows: list[tuple[str, Summary | None, float | None, float | None]]) -> str:
    """Per run: median, quartiles and notch interval of the re-evaluations (notch: median
    +- 1.57 IQR / sqrt n), the best single search trial and the best individual's mean.

    ``rows``: (run, summary, best search trial's fitness, best individual's mean).
    """
    header = (
        "configuration",
        "n",
        "median",
        "q1",
        "q3",
        "notch low",
        "notch high",
        "best trial",
        "best ind. mean",
    )
    table: list[tuple[str, ...]] = [header]
    for run, s, best_trial, best_mean in rows:
        trial_text = "-" if best_trial is None else f"{best_trial:.3f}"
        if s is None:
            table.append((run, "0", *["-"] * 5, trial_text, "-"))
            continue
        mean_text = "-" if best_mean is None else f"{best_mean:.3f}"
        table.append(
            (
                run,
                str(s.n),
                *(f"{v:.3f}" for v in (s.median, s.q1, s.q3, s.notch_low, s.notch_high)),
                trial_text,
                mean_text,
            )
        )
    return status.format_table(table)


REEVALUATION_NOTE = (
    "recommended: the optimiser's recommendation after n trials, re-evaluated R times per "
    "episode; top-k: the K best by mean fitness of the first n trials, R times each (at "
    "the budget: the protocol's own); median and mean of the values, falls among them "
    "(the mean counts every fall: what a gait does when walked again)"
)


def reevaluation_table(rows: Sequence[reevaluate.Row]) -> str:
    """Per run, kind and n: episodes, values, median and quartiles of the re-evaluations."""
    table: list[tuple[str, ...]] = [
        ("run", "kind", "n", "episodes", "values", "median", "q1", "q3", "mean", "falls")
    ]
    for r in rows:
        s = r.summary
        numbers = ["-"] * 3 if s is None else [f"{v:.3f}" for v in (s.median, s.q1, s.q3)]
        table.append(
            (r.run, r.kind, str(r.at_trials), str(r.episodes), str(0 if s is None else s.n))
            + tuple(numbers)
            + ("-" if r.mean is None else f"{r.mean:.3f}", str(r.falls))
        )
    return status.format_table(table)


def _params_table(params: dict[str, float], searched: tuple[str, ...], start: GaitParams) -> str:
    table: list[tuple[str, ...]] = [("parameter", "value", "unit", "start", "searched")]
    for name, value in params.items():
        p = PARAMETER_BY_NAME[name]
        mark = "yes" if name in searched else ""
        table.append((name, f"{value:.4f}", p.unit, f"{getattr(start, name):.4f}", mark))
    return status.format_table(table)
