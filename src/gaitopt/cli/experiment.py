"""``gaitopt experiment``: the paper's protocol for a figure or a configuration, its
dry run (the estimated time), and ``gaitopt configs``, the shipped configurations.

The plans of a group's runs are built and checked here before anything runs or is
written (:func:`plans`, also ``gaitopt optimize``'s); :func:`execute` runs them on
the workers the options name.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
from typing import Any

from gaitopt import limits
from gaitopt.cli import options
from gaitopt.cli.argtypes import ranged
from gaitopt.cli.guards import guarded
from gaitopt.cli.own_robot import robot_override
from gaitopt.experiments import config as cfg
from gaitopt.experiments.engine import Engine, RunPlan, check_optimizer, resolved_settings
from gaitopt.experiments.executors import make_executor
from gaitopt.experiments.objectives import make_objective
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.progress import ProgressBar
from gaitopt.experiments.results import run_result
from gaitopt.experiments.store import StoreError
from gaitopt.experiments.tables import SUMMARY_NOTE, summary_table
from gaitopt.terminal import count_printer, counted


def add_execution(parser: argparse.ArgumentParser, *, seed: str) -> None:
    """Where a run is stored and run, and how: ``--db``, ``--workers`` or
    ``--scheduler``, ``--seed`` (``seed`` says its default), ``--json``, ``--quiet``,
    ``--physics-steps-per-tick``, ``--robot``."""
    options.add_db(parser)
    options.add_workers_or_scheduler(parser)
    options.add_seed(
        parser, f"experiment seed every trial seed derives from (default: {seed})", default=None
    )
    options.add_json(parser)
    options.add_quiet(parser)
    options.add_physics(parser, from_config=True)
    options.add_robot(parser, from_config=True)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``experiment`` to the ``gaitopt`` parser."""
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
    options.add_trials(p, "trials per episode (default: the file's, 1000)")
    p.add_argument(
        "--top",
        type=ranged(limits.TOP_K),
        default=None,
        help="K, best individuals taken from each episode (default: 10)",
    )
    options.add_reevals(p, of="each of them", default="10")
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="print the estimated time (from calibration trials), in all and left after "
        "the trials --db already holds, and stop: nothing is run on workers, nothing is "
        "written",
    )
    add_execution(p, seed="the file's, 0")
    p.set_defaults(func=experiment_command)


def register_configs(subparsers: argparse._SubParsersAction) -> None:
    """Add ``configs`` to the ``gaitopt`` parser."""
    p = subparsers.add_parser("configs", help="list the shipped configurations")
    p.set_defaults(func=configs_command)


def plans(group: cfg.Group, *, search_only: bool, overrides: dict[str, Any]) -> list[RunPlan]:
    """The runs of ``group`` with ``overrides`` (None: the file's), every one checked
    (objective, optimiser, settings) before anything runs or is written."""
    made = []
    for reference in group.configurations:
        config = reference.with_overrides(**overrides)
        objective = make_objective(config)
        made.append(
            RunPlan(
                cfg.run_name(config, reference),
                config,
                group.source,
                objective,
                search_only=search_only,
            )
        )
    checked = []
    for plan in made:  # everything checked before anything runs or is written
        plan.objective.check()
        check_optimizer(plan.config)
        resolved = resolved_settings(plan.config)
        checked.append(dataclasses.replace(plan, resolved_settings=resolved))
    return checked


def execute(planned: list[RunPlan], args: argparse.Namespace, label: str) -> None:
    """Run ``planned`` into ``--db`` on ``--workers`` or ``--scheduler``, a progress bar
    named ``label`` on stderr unless ``--quiet``."""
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
                Engine(store, executor, planned, listener=progress).run()
        finally:
            executor.close()
            if progress is not None:
                progress.finish()


@guarded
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
        "robot": robot_override(args),
    }
    planned = plans(group, search_only=False, overrides=overrides)
    if args.dry_run:
        return _dry_run(group, planned, args)
    execute(planned, args, group.name)
    with open_store(args.db) as store:
        results = [run_result(store, p.run) for p in planned]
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


@guarded
def configs_command(args: argparse.Namespace) -> int:
    """``gaitopt configs``: every shipped group and configuration."""
    for name, group in cfg.builtin_groups().items():
        print(f"{name}: {group.description}")
        for c in group.configurations:
            print(f"  {c.name:22s} {c.description}")
    return 0
