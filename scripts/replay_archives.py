"""Import committed archives and replay a sample of their trials with today's code.

    python scripts/replay_archives.py [ARCHIVE ...] [--n 100] [--seed 0] [--after UTC]

Each archive (default: every ``docs/data/study/*.jsonl.xz``) is imported into a
fresh temporary store, which checks that it imports at all. Then ``--n`` of its
stored trials, drawn at random over all its runs (search trials and
re-evaluations), are run again from their stored vector and seed through the
configuration their run's stored identity rebuilds to; the script prints per
archive how many give the stored outcome bit for bit (fitness, distance, time,
fall, reason, speeds). ``--after`` draws only trials finished at or after that
time (fig3's first episodes were stored by an older MuJoCo release,
docs/reproduction.md). Exit code 1 if any replayed trial differs.
"""

from __future__ import annotations

import argparse
import json
import sqlite3
import sys
import tempfile
from pathlib import Path

import numpy as np

from gaitopt.experiments import archive
from gaitopt.experiments import config as cfg
from gaitopt.experiments.objectives import make_objective
from gaitopt.experiments.opening import open_store

COMPARED = ("fitness", "distance_m", "time_s", "fell", "reached", "reason", "speed_mps")
STUDY = Path(__file__).resolve().parents[1] / "docs" / "data" / "study"


def replay(path: Path, n: int, rng: np.random.Generator, after: str) -> tuple[int, int]:
    """(trials replayed, trials that gave their stored outcome) of one archive."""
    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "replay.sqlite"
        with open_store(db) as store:
            archive.import_into(store, archive.read(path), str(path))
            identities = {r.name: r.identity for r in store.runs()}
        conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        rows = conn.execute(
            "SELECT run, x, seed, fitness, distance_m, time_s, fell, reached, reason, "
            "speed_mps FROM trials WHERE finished_utc >= ? ORDER BY rowid",
            (after,),
        ).fetchall()
        conn.close()
    objectives = {}
    same = 0
    picks = rng.choice(len(rows), min(n, len(rows)), replace=False)
    for i in sorted(picks):
        run, x, seed, *stored = rows[i]
        if run not in objectives:
            objectives[run] = make_objective(cfg.from_identity(identities[run]))
        outcome = objectives[run](json.loads(x), int(seed))
        got = [outcome.get(k) for k in COMPARED]
        got[COMPARED.index("fell")] = int(bool(got[COMPARED.index("fell")]))
        got[COMPARED.index("reached")] = int(bool(got[COMPARED.index("reached")]))
        if got == list(stored):
            same += 1
        else:
            print(f"  {run} seed {seed}: stored {stored}, now {got}", file=sys.stderr)
    return len(picks), same


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("archives", nargs="*", type=Path)
    parser.add_argument("--n", type=int, default=100, help="trials per archive")
    parser.add_argument("--seed", type=int, default=0, help="which trials are drawn")
    parser.add_argument("--after", default="", help="only trials finished at or after (UTC)")
    args = parser.parse_args()
    paths = args.archives or sorted(STUDY.glob("*.jsonl.xz"))
    rng = np.random.default_rng(args.seed)
    bad = 0
    for path in paths:
        done, same = replay(path, args.n, rng, args.after)
        bad += done - same
        print(f"{path.name:24s} imported; {same} of {done} trials replayed bit for bit")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
