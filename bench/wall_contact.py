"""How often a stored run's search reaches the walls of its box, and how near its
recommendations lie to them.

race-cma6 differs from race-cma5 only where a candidate is drawn beyond a wall of
[0, 1]^N (clipped onto it, not mirrored back: docs/optimizers.md, "race-cma6"). Read
from a committed archive of the study, this says how much that can matter on the
gait: per run, the share of its search trials with a coordinate within ``--near`` of
a wall (in units of the parameter's range), and the distance of each episode's
recommendation (``best_x``) from its nearest wall, median and least.

    python bench/wall_contact.py docs/data/study/successor-wide.jsonl.xz

With ``--problem NAME:N`` the files are instead the synthetic bench's records
(``bench/optimizers_synthetic.py --out``): per configuration on that problem, the
median and least distance of its recommendations from the nearest wall.

    python bench/wall_contact.py docs/data/bench/heldout13-1000.jsonl.xz \\
        --problem cliff-wall-stumbles:4
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from gaitopt.experiments.archive import ArchiveError, read
from gaitopt.optim.evaluate import read_records
from gaitopt.optim.problems import parse_problem_at


def wall_distance(xs: np.ndarray) -> np.ndarray:
    """The distance of each row of ``xs`` (n, N), in [0, 1]^N, from the box's nearest
    wall: min over coordinates of min(x, 1 - x); shape (n,)."""
    xs = np.atleast_2d(np.asarray(xs, dtype=float))
    return np.minimum(xs, 1.0 - xs).min(axis=1)


def _column(table, name: str, run: str) -> list:
    key = table.columns.index(name)
    return [row[key] for row in table.of_run(run)]


def _vectors(texts: list) -> np.ndarray:
    return np.asarray([json.loads(t) if isinstance(t, str) else t for t in texts], dtype=float)


def bench_rows(records: list[dict], problem: str, dim: int) -> list[str]:
    """Table rows, one per configuration of the synthetic bench's ``records`` on
    ``problem`` at ``dim`` (at each trial budget): runs, and the median and least distance
    of their recommendations (``best_x``) from the nearest wall."""
    groups: dict[tuple[int, str], list[list[float]]] = {}
    for r in records:
        if r["problem"] == problem and r["dim"] == dim:
            groups.setdefault((r["trials"], r["config"]), []).append(r["best_x"])
    rows = []
    for (trials, config), xs in sorted(groups.items()):
        dist = wall_distance(np.asarray(xs))
        rows.append(
            f"| {config} | {trials} | {len(xs)} | {np.median(dist):.4f}, {dist.min():.4f} |"
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("archives", nargs="+", type=Path)
    parser.add_argument("--near", type=float, default=0.02, help="box units (default 0.02)")
    parser.add_argument(
        "--problem", metavar="NAME:N", help="read the files as the synthetic bench's records"
    )
    args = parser.parse_args(argv)
    if not 0.0 < args.near < 0.5:
        print("error: --near must lie in (0, 0.5)", file=sys.stderr)
        return 2
    if args.problem is not None:
        try:
            problem, dim = parse_problem_at(args.problem)
            records = [r for path in args.archives for r in read_records(path)]
        except (ValueError, OSError, KeyError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print("| configuration | trials | runs | distance from the nearest wall: median, least |")
        print("|---|---|---|---|")
        print("\n".join(bench_rows(records, problem, dim)))
        return 0
    print(
        f"| run | search trials | within {args.near:g} of a wall | recommendations | "
        "their distance from the nearest wall: median, least |"
    )
    print("|---|---|---|---|---|")
    for path in args.archives:
        try:
            archive = read(path)
        except ArchiveError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        trials, episodes = archive.table("trials"), archive.table("episodes")
        for run in archive.runs:
            phases = _column(trials, "phase", run) if trials else []
            xs = _column(trials, "x", run) if trials else []
            search = _vectors([x for x, p in zip(xs, phases, strict=True) if p == "search"])
            best = _vectors([x for x in _column(episodes, "best_x", run) if x] if episodes else [])
            near = float(np.mean(wall_distance(search) < args.near)) if search.size else 0.0
            dist = wall_distance(best) if best.size else np.array([np.nan])
            print(
                f"| {run} | {len(search)} | {100 * near:.1f} % | {len(best)} | "
                f"{np.median(dist):.3f}, {dist.min():.3f} |"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
