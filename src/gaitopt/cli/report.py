"""``gaitopt report`` (the HTML pages of every stored experiment) and ``gaitopt
findings`` (the paper's findings tested on the stored runs).

Argument parsing, and the reading of the store that the findings' tables need; the
tests, tables and pages are :mod:`gaitopt.report`. Bad input: one line on stderr,
exit 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gaitopt.cli import options
from gaitopt.cli.argtypes import fail
from gaitopt.cli.options import video_settings
from gaitopt.outputs import OutputError, check_folder
from gaitopt.terminal import counted, step_printer

DEFAULT_OUT = Path("report")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``gaitopt report`` to the ``gaitopt`` parser."""
    p = subparsers.add_parser(
        "report",
        help="one self-contained HTML page per stored experiment, with figures and a video",
        description="For every experiment in --db: notched box plots with pairwise "
        "Mann-Whitney U tests, Fig. 5 for every run, the best gait as a video with "
        "Table II and Fig. 1, the configurations and how long it took. Writes "
        "OUT/<experiment>.html (images and video embedded), the PNGs and MP4 in "
        "OUT/<experiment>/, and OUT/index.html. Run it again after more trials to update.",
    )
    options.add_db(p)
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"folder ({DEFAULT_OUT})")
    p.add_argument("--no-video", action="store_true", help="no video of the best gait")
    p.add_argument(
        "--link", action="store_true", help="link images and video instead of embedding them"
    )
    options.add_video_options(p, frame=(480, 270), fps=15.0)
    options.add_quiet(p)
    p.set_defaults(func=report_command)

    p = subparsers.add_parser(
        "findings",
        help="the paper's findings (Sec. VIII) tested on the stored runs, one verdict each",
        description=(
            "Prints docs/reproduction.md's tables as markdown. For every finding of "
            "Sec. VIII whose group (fig2, fig3, params) is in --db: both configurations' "
            "medians, quartiles, notch intervals and best individuals; the exact "
            "Mann-Whitney U test on the episode medians and the test on all "
            "re-evaluations, both Holm-adjusted over the group's comparisons; a verdict "
            "from the episode-level test; and a line counting the verdicts. Then: which "
            "method a team should use (fig2 and peers, from gaitopt reevaluate); every "
            "parameter set of params against P1, and where its search moved each "
            "parameter; a control (one configuration stored in two groups under two "
            "names, tested as a finding is); race-cma's lead tested on the group "
            "confirm, where it is stored; and each run's trials, core-hours, wall time "
            "and best gait's speed. On the whole study this takes a minute or two; on a "
            "terminal, stderr says what it is doing meanwhile."
        ),
    )
    options.add_db(p)
    p.add_argument(
        "--group",
        action="append",
        metavar="NAME",
        help="only the findings of this group (fig2, fig3, params); repeatable",
    )
    options.add_quiet(p)
    p.set_defaults(func=findings_command)


REPORT_MODULES = ("matplotlib",)
VIDEO_MODULES = ("PIL", "imageio_ffmpeg")
"""What ``gaitopt report`` imports from its extra (the video's only without --no-video)."""


def missing_modules(names: Sequence[str]) -> list[str]:
    """Those of ``names`` that cannot be imported here (looked up, not imported)."""
    import importlib.util

    missing = []
    for name in names:
        try:
            found = importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            missing.append(name)
    return missing


def report_command(args: argparse.Namespace) -> int:
    """``gaitopt report``: write the pages, print where they are."""
    from gaitopt.report.video import select_headless_gl

    if not args.no_video:
        select_headless_gl()  # before anything imports mujoco
    from gaitopt.experiments.opening import open_store
    from gaitopt.experiments.store import StoreError
    from gaitopt.report.html import ReportSettings, write_report
    from gaitopt.report.video import VideoError

    try:
        video = None if args.no_video else video_settings(args, "")
        check_folder(args.out, option="--out")
    except (ValueError, OutputError) as exc:
        return fail(str(exc))
    missing = missing_modules(REPORT_MODULES + (() if args.no_video else VIDEO_MODULES))
    if missing:  # said before --out is made: a refused report leaves no folder
        return fail(
            f"the report needs its extra: pip install 'gaitopt[report]' (no module "
            f"{', '.join(missing)}); nothing written"
        )
    settings = ReportSettings(video=video, embed=not args.link)

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"report: {message}", file=sys.stderr, flush=True)

    try:
        with open_store(args.db, read_only=True) as store:
            pages = write_report(store, args.out, settings=settings, progress=progress)
    except StoreError as exc:
        return fail(str(exc))
    except VideoError as exc:
        return fail(f"{exc} (or use --no-video)")
    except ImportError as exc:
        return fail(f"the report needs its extra: pip install 'gaitopt[report]' ({exc})")
    if not pages:
        print(f"{args.db}: no experiments stored yet; wrote {args.out / 'index.html'}")
    for page in pages:
        print(page.path)
    return 0


def findings_command(args: argparse.Namespace) -> int:
    """``gaitopt findings``: the verdict table of docs/reproduction.md, as markdown."""
    from gaitopt.experiments.config import ConfigError
    from gaitopt.experiments.engine import ReplayError
    from gaitopt.experiments.opening import open_store
    from gaitopt.experiments.store import StoreError
    from gaitopt.report import (
        ablation,
        calibration,
        clip,
        confirm,
        fair,
        findings,
        lookahead,
        mirrored,
        moves,
        replicates,
        short_race,
        successor,
        wide,
    )
    from gaitopt.report import data as rdata
    from gaitopt.report import team as teams

    known = list(dict.fromkeys(f.group for f in findings.PAPER_FINDINGS))
    # the successors' pre-registered reads, in the order their sections print, each with
    # whether it reads the team table's runs too (at its budget) or the confirming
    # groups' only
    successor_reads = (
        (successor, True),
        (ablation, False),
        (mirrored, False),
        (lookahead, False),
        (wide, False),
        (clip, True),
        (short_race, False),
    )
    # the groups read by their episodes' recommendations: confirm, fair, the successors'
    tested = (
        confirm.GROUP,
        fair.GROUP,
        *(group for read, _ in successor_reads for group in read.GROUPS),
    )
    chosen = args.group or known
    unknown = [g for g in chosen if g not in known]
    if unknown:
        return fail(f"--group {unknown[0]!r}: the paper's findings are in {', '.join(known)}")
    progress = step_printer("findings", quiet=args.quiet)
    try:
        with open_store(args.db, read_only=True) as store:
            progress(f"reading the trials of {counted(len(store.runs()), 'run')}")
            everything = rdata.load_experiments(store)
            progress("reading the re-evaluations (the team's tables)")
            team = teams.stored_entries(store, everything)
            team_missing = _team_missing(store, everything)
            confirming = teams.stored_entries(
                store,
                everything,
                tested,
                early=(),
                kinds=(teams.RECOMMENDED, teams.TOP_K, teams.OWN, teams.COMMON),
            )
            extra = _extra_costs(store, everything)
            moved = {
                run.configuration: moves.run_moves(
                    run.identity, moves.best_of_each_episode(store.individuals(run.name))
                )
                for e in everything
                if e.name == findings.PARAMS_GROUP and (args.group is None or e.name in chosen)
                for run in e.runs
                if moves.measurable(run.identity)
            }
            calibrated = []
            if args.group is None:
                progress("replaying race-cma's episodes (how sure it says it is)")
                calibrated = calibration.calibrations(store)
    except (StoreError, ReplayError, ConfigError) as exc:
        return fail(str(exc))
    progress("testing the findings")
    groups = chosen if args.group else [*known, *teams.TEAM_GROUPS, *tested]
    experiments = [e for e in everything if e.name in groups]
    if not experiments:
        print(f"{args.db}: no runs of {', '.join(dict.fromkeys(groups))} stored yet")
        return 0
    wanted = [f for f in findings.PAPER_FINDINGS if f.group in chosen]
    sections = []
    moved = {name: m for name, m in moved.items() if m and m[0].deltas}
    if moved:
        sections.append(
            f"## Sec. VIII-C: where the search moved each parameter\n\n{moves.table(moved)}"
        )
    controls = replicates.replicates(experiments)
    if controls:
        sections.append(f"## {replicates.HEADING}\n\n" + replicates.table(controls))
    runs = {r.name: r for e in experiments if e.name == confirm.GROUP for r in e.runs}
    if runs:
        episodes = {name: (r.episodes_done, r.episodes_planned) for name, r in runs.items()}
        sections.append(
            "## race-cma's lead on episodes of its own (group confirm)\n\n"
            + confirm.section(confirming, episodes)
        )
    fairs = {
        r.name: (r.episodes_done, r.episodes_planned)
        for e in experiments
        if e.name == fair.GROUP
        for r in e.runs
    }
    if fairs:
        sections.append(fair.section(confirming, fairs))
    # (episodes done, planned) of every run: the successor and ablation groups read
    # runs of other groups too
    every = {r.name: (r.episodes_done, r.episodes_planned) for e in experiments for r in e.runs}
    for read, reads_team in successor_reads:
        if any(e.name in read.GROUPS for e in experiments):
            sections.append(read.section([*team, *confirming] if reads_team else confirming, every))
    if calibrated:
        sections.append(
            f"## {calibration.HEADING}\n\n"
            + calibration.table(calibrated)
            + "\n\n"
            + calibration.NOTE
        )
    team = teams.complete_rules(team) if args.group is None else ()
    missing = teams.missing_note(team_missing) if args.group is None else ""
    print(findings.page(experiments, wanted, team, extra, sections, missing))
    return 0


def _extra_costs(store: Any, experiments: list[Any]) -> dict[str, tuple[int, float]]:
    """By run name: its ``gaitopt reevaluate`` trials and their wall seconds added up."""
    out = {}
    for e in experiments:
        for run in e.runs:
            rows = store.extra_reevals(run.name)
            if rows:
                out[run.name] = (len(rows), sum(r.duration_s for r in rows))
    return out


def _team_missing(
    store: Any, experiments: list[Any]
) -> list[tuple[str, str, tuple[int, ...], int, float]]:
    """Per team group and kind of re-evaluation: (group, kind, the n of its command, the
    trials not stored, their core-hours at each run's mean re-evaluation time), counted
    from the stored rows (:func:`gaitopt.experiments.reevaluate.missing_trials`)."""
    from gaitopt.experiments import reevaluate
    from gaitopt.report import team as teams

    infos = {i.name: i for i in store.runs()}
    out = []
    for e in experiments:
        if e.name not in teams.TEAM_GROUPS:
            continue
        runs = [infos[r.name] for r in e.runs if r.name in infos]
        budgets = {int(i.identity.get("budget_trials") or 0) for i in runs} - {0}
        at = tuple(sorted({*teams.TEAM_AT_TRIALS, *budgets}))
        for kind in reevaluate.KINDS:
            trials, seconds = 0, 0.0
            for info in runs:
                n = reevaluate.missing_trials(store, info, kind, at)
                trials += n
                seconds += n * reevaluate.trial_seconds(store, info.name) if n else 0.0
            out.append((e.name, kind, at, trials, seconds / 3600))
    return out
