"""Is race-cma as sure as it says, on the gait? Its estimate's standard error against
what its recommended gait does when re-evaluated.

    python bench/race_cma_calibration.py --db study.sqlite [--run NAME ...]

For every race-cma run of the store (or the ``--run``s named) and every finished
episode with re-evaluations of its recommendation (``gaitopt reevaluate``, kind
``recommended``, at each n stored): the optimiser is rebuilt by replaying the
episode's first n stored trials (``gaitopt.experiments.reevaluate.replay``, the
command's own replay, checked vector by vector), asked ``recommend()`` (its
fall-aware estimate E, standard error SE, n trials), and compared with the R
re-evaluations of that vector (fresh seeds; mean m, standard deviation s):

    d = E - m,    z = d / sqrt(SE^2 + s^2 / R)

An honest standard error puts |z| <= 1.96 in about 95 % of the episodes and z near
0 (positive: optimistic). The R re-evaluations are themselves a noisy measure of the
gait's expected fitness, hence their share of the denominator. Replay only: no trial
is simulated, the store is opened read-only (a running study may keep writing it).
Prints one markdown table, a row per (run, n).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path

from gaitopt.experiments.engine import registry_optimizer, same_request
from gaitopt.experiments.reevaluate import RECOMMENDED, replay, target
from gaitopt.experiments.store import open_store

METHOD = "race-cma"
Z_95 = 1.96


def episode_row(optimizer, trials, budget: int, n: int, reevals, where: str) -> dict:
    """One episode at n trials: the estimate, its error, the re-evaluations, z."""
    replay(optimizer, trials, budget=budget, stop=n, where=where)
    rec = optimizer.recommend()
    if not all(same_request(r.x, tuple(float(v) for v in rec.x)) for r in reevals):
        raise SystemExit(f"{where}: the replayed recommendation is not the re-evaluated vector")
    values = [r.fitness for r in reevals]
    m = statistics.fmean(values)
    s = statistics.stdev(values) if len(values) > 1 else 0.0
    se = float(rec.std_error)
    d = float(rec.mean_value) - m
    both = math.hypot(se, s / math.sqrt(len(values)))
    return {"se": se, "d": d, "z": d / both if both > 0 else math.copysign(math.inf, d)}


def run_rows(store, info, runs: set[str] | None) -> list[dict]:
    """The rows of one run, a row per n of its recommendation's re-evaluations."""
    if info.identity.get("optimizer", {}).get("method") != METHOD:
        return []
    if runs is not None and info.name not in runs:
        return []
    plan = target(store, info)
    if plan is None:
        return []
    config = plan.plan.config
    extra = store.extra_reevals(info.name, kind=RECOMMENDED)
    out = []
    for n in sorted({r.at_trials for r in extra}):
        episodes = []
        for episode in plan.episodes:
            reevals = [r for r in extra if r.at_trials == n and r.episode == episode]
            if not reevals:
                continue
            where = f"run {info.name!r}, episode {episode + 1}, n {n}"
            trials = store.search_trials(info.name, episode)
            optimizer = registry_optimizer(config, episode)
            episodes.append(episode_row(optimizer, trials, config.budget_trials, n, reevals, where))
        if episodes:
            out.append({"run": info.name, "n": n, "episodes": episodes})
    return out


def format_rows(rows: list[dict]) -> str:
    """The markdown table: per (run, n) the episodes, the median SE, the mean and median
    d, how many episodes lie within 1.96 of the combined error, and the median z.

    The mean of d is the estimate's bias (the re-evaluations' mean is unbiased); its
    median is not: a gait that falls in a few percent of its trials walks in all R = 10
    re-evaluations of most episodes, so the median episode's m lies above the gait's
    expected fitness."""
    lines = [
        "| run | trials read | episodes | median SE | estimate - re-evaluations: mean, median "
        "| within 1.96 | median z |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        eps = row["episodes"]
        inside = sum(abs(e["z"]) <= Z_95 for e in eps)
        lines.append(
            f"| {row['run']} | {row['n']} | {len(eps)} "
            f"| {statistics.median(e['se'] for e in eps):.3f} "
            f"| {statistics.fmean(e['d'] for e in eps):+.3f}, "
            f"{statistics.median(e['d'] for e in eps):+.3f} "
            f"| {inside}/{len(eps)} | {statistics.median(e['z'] for e in eps):+.2f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--db", type=Path, required=True, help="a store with race-cma runs")
    ap.add_argument("--run", action="append", help="only this run (repeatable)")
    args = ap.parse_args(argv)
    if not args.db.is_file():
        print(f"{args.db}: no such database", file=sys.stderr)
        return 2
    runs = None if args.run is None else set(args.run)
    with open_store(args.db, read_only=True) as store:
        rows = [row for info in store.runs() for row in run_rows(store, info, runs)]
    if not rows:
        print(f"{args.db}: no race-cma run with re-evaluated recommendations", file=sys.stderr)
        return 2
    print(format_rows(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
