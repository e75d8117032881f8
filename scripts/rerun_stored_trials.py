"""Rerun stored search trials with the installed MuJoCo; count those it reproduces.

    python scripts/rerun_stored_trials.py DB RUN [RUN ...] [--split UTC] [--n N]

For each run, N random stored trials finished before ``--split`` (an ISO time,
compared as text with the store's ``finished_utc``) and N after it are rerun from
their stored vector and seed; it prints how many give the stored fitness bit for
bit, and the largest difference. Run it once per MuJoCo release (for example with
``pip install --target DIR mujoco==4.0.1 mujoco-core==4.0.1`` and ``PYTHONPATH=DIR``)
to tell which release stored which trials (docs/reproduction.md, "Two MuJoCo
releases in fig3"). Reads DB only.
"""

from __future__ import annotations

import argparse
import json
import sqlite3

import numpy as np

from gaitopt.experiments import config as cfg
from gaitopt.experiments.objectives import make_objective
from gaitopt.experiments.opening import open_store
from gaitopt.versions import library_versions


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("db")
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--split", default="2026-12-16T15:31", help="ISO time (UTC)")
    parser.add_argument("--n", type=int, default=5, help="trials on each side")
    parser.add_argument("--seed", type=int, default=0, help="which trials are drawn")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    with open_store(args.db) as store:
        identities = {r.name: r.identity for r in store.runs()}
    conn = sqlite3.connect(f"file:{args.db}?mode=ro", uri=True)
    print(f"mujoco {library_versions()['mujoco']}")
    for run in args.runs:
        objective = make_objective(cfg.from_identity(identities[run]))
        for side, op in (("before", "<"), ("after", ">=")):
            rows = conn.execute(
                f"SELECT x, seed, fitness FROM trials WHERE run = ? AND phase = 'search' "
                f"AND finished_utc {op} ? ORDER BY episode, trial_index",
                (run, args.split),
            ).fetchall()
            if not rows:
                print(f"{run:16s} {side:6s} no trials")
                continue
            picks = rng.choice(len(rows), min(args.n, len(rows)), replace=False)
            diffs = []
            for i in picks:
                x, seed, fitness = rows[i]
                diffs.append(abs(objective(json.loads(x), int(seed))["fitness"] - fitness))
            same = sum(d == 0 for d in diffs)
            print(
                f"{run:16s} {side:6s} {len(rows):6d} stored, {same} of {len(picks)} rerun "
                f"bit for bit, largest difference {max(diffs):.1e}"
            )


if __name__ == "__main__":
    main()
