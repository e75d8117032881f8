"""What a database holds and what is done with it: ``gaitopt status``, ``export``,
``import`` and ``reevaluate``.

Each reads ``--db`` read-only first and checks everything it was given before it
writes (import and reevaluate) or creates a file (export).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from gaitopt import limits
from gaitopt.cli import options
from gaitopt.cli.argtypes import fail, ranged
from gaitopt.cli.guards import guarded
from gaitopt.experiments import archive, reevaluate, status
from gaitopt.experiments import config as cfg
from gaitopt.experiments.executors import make_executor
from gaitopt.experiments.export import FORMATS, export
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.progress import ProgressBar
from gaitopt.experiments.store import StoreError
from gaitopt.experiments.tables import REEVALUATION_NOTE, reevaluation_table
from gaitopt.outputs import check_file
from gaitopt.terminal import counted, step_printer

EXPORT_FORMATS = (*FORMATS, "archive")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add status, export, import and reevaluate to the ``gaitopt`` parser."""
    p = subparsers.add_parser(
        "status",
        help="what a database holds and what would resume",
        description="Every run in --db: episodes done / planned, search trials and "
        "re-evaluations stored / planned, the best single search trial, and its state: "
        "finished, running (pid N: another process holds the database), waiting (a run "
        "without trials while it does), would resume. A run of gaitopt optimize plans no "
        "re-evaluations.",
    )
    options.add_db(p)
    options.add_json(p, "the runs")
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
    options.add_db(p)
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
    options.add_run_selection(p, examples="fig2, pgrl2")
    p.set_defaults(func=export_command)

    p = subparsers.add_parser(
        "import",
        help="read an archive (gaitopt export) back into a database",
        description="Adds the archive's runs to --db (created if missing). A run the "
        "database already holds with exactly the same rows is left as it is; one it holds "
        "with anything else is refused, and then nothing is imported.",
    )
    p.add_argument("file", type=Path, metavar="FILE", help=f"an archive ({archive.SUFFIX})")
    options.add_db(p, of=" to import into")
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
        "episodes, median and quartiles. Hand-tuned references and robot runs are left out. "
        "--kind own: each method's own output instead (PGRL its current policy, PSO its "
        "global best; for the others it is their recommendation, whose rows it reads); "
        "--kind common: the vector of highest shrunken mean among the first n trials, the "
        "same rule for every method.",
    )
    options.add_db(p)
    options.add_run_selection(p, examples="fig3, pgrl2")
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
        "--kind",
        nargs="+",
        choices=reevaluate.KINDS,
        default=None,
        metavar="KIND",
        help="what to re-evaluate: recommended, top-k, own, common "
        f"(default: {' '.join(reevaluate.DEFAULT_KINDS)})",
    )
    options.add_reevals(p, of="each chosen vector", default="the run's R")
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="choose the vectors and say how many trials would run, per run and kind; "
        "run nothing, store nothing",
    )
    options.add_workers_or_scheduler(p)
    options.add_json(p, "the table")
    options.add_quiet(p)
    p.set_defaults(func=reevaluate_command)


@guarded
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


@guarded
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


@guarded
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


@guarded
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
        kinds = reevaluate.check_kinds(args.kind)
        planned = reevaluate.plan(store, targets, at, reevals=args.reevals, kinds=kinds)
        if args.dry_run:
            print(_dry_run(store, targets, at, planned, args.reevals, kinds))
            return 0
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
                    store,
                    executor,
                    targets,
                    at,
                    planned,
                    reevals=args.reevals,
                    listener=progress,
                    kinds=kinds,
                ).run()
        finally:
            executor.close()
            if progress is not None:
                progress.finish()
        rows = reevaluate.rows(store, targets, at, kinds)
    if args.json:
        print(json.dumps({"db": str(args.db), "rows": [r.as_dict() for r in rows]}, indent=2))
        return 0
    print(reevaluation_table(rows))
    print(REEVALUATION_NOTE)
    return 0


def _dry_run(
    store: Any,
    targets: list[reevaluate.Target],
    at: dict[str, tuple[int, ...]],
    planned: list[tuple[int, reevaluate.Choice]],
    reevals: int | None,
    kinds: tuple[str, ...],
) -> str:
    """``reevaluate --dry-run``: per run and kind, the trials that would run, and their
    core-hours at the mean wall time of the run's re-evaluations
    (:func:`~gaitopt.experiments.reevaluate.trial_seconds`)."""
    todo, stored = reevaluate.tasks(store, targets, at, planned, reevals=reevals, kinds=kinds)
    counts: dict[tuple[int, str], int] = {}
    for i, choice, _rep in todo:
        counts[(i, choice.kind)] = counts.get((i, choice.kind), 0) + 1
    table: list[tuple[str, ...]] = [("run", "kind", "n", "trials", "core-hours")]
    total_h = 0.0
    for (i, kind), count in sorted(counts.items()):
        t = targets[i]
        hours = count * reevaluate.trial_seconds(store, t.run) / 3600
        total_h += hours
        n = ", ".join(str(n) for n in at[t.run])
        if kind == reevaluate.RECOMMENDED and kind not in kinds:
            kind = f"{reevaluate.OWN} (its recommendation)"
        table.append((t.run, kind, n, str(count), f"{hours:.3g}"))
    lines = [status.format_table(table)] if counts else []
    lines.append(
        f"would run {counted(len(todo), 'trial')} (about {total_h:.3g} core-hours at the "
        f"runs' mean re-evaluation time); {counted(stored, 'trial')} already stored; "
        "nothing run (--dry-run)"
    )
    return "\n".join(lines)
