"""A trial's CPU cost on this code against an older commit's, measured in one run.

    python bench/cost_before_after.py [--old 9e8b32d] [--new COMMIT] [--repeats 7]
        [--batch 10] [--json]

Checks ``--old`` (default ``9e8b32d``: the code when issue 11 was filed, the 2.008 ms
model and the trial loop as they were) out into a temporary ``git worktree``
(removed afterwards), and the new code is this checkout's ``src/`` as it is on disk
(or ``--new COMMIT``, checked out the same way). Each version runs in a subprocess
of its own (``PYTHONPATH=<its tree>/src``), which compiles its model and runs a
short warm-up trial outside the timing; then, ``--repeats`` times, alternately
(old, new, old, new, ...: one process works while the other waits), each times in
its own CPU time (``time.process_time``) a default 4.5 m trial
(``run_trial(DEFAULTS, TrialSettings(), 0)``) and a batch of ``--batch`` random P1
gaits (uniform in P1's box, fixed seeds; each process draws them and the two
must agree). It prints the best
CPU seconds of each version, the ratios new / old, the simulated seconds of each
version's trials, the load average and the commits. Every setting is each
version's default: the comparison includes whatever changed in between (the
model's timestep as much as the loop).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
GAIT_SEED = 2026
"""Seeds the batch's random gaits (the trial seeds are 500, 501, ...)."""
FIRST_BATCH_SEED = 500

# The worker uses only what both versions have: run_trial, TrialSettings, DEFAULTS, P1.
WORKER = r"""
import hashlib, json, sys, time
import numpy as np
from gaitopt.params import DEFAULTS, P1
from gaitopt.sim.trial import TrialSettings, run_trial, shared_robot

n_gaits, gait_seed, first_seed = map(int, sys.argv[1:4])
units = np.random.default_rng(gait_seed).uniform(0.0, 1.0, (n_gaits, P1.n_dims))
gaits = [(P1.to_physical(u, DEFAULTS), first_seed + i) for i, u in enumerate(units)]
shared_robot()  # compile the model outside the timing
run_trial(DEFAULTS, TrialSettings(d_exp_m=100.0, time_limit_s=1.0), 0)  # warm-up
digest = hashlib.sha256(repr((P1.names, units.tolist())).encode()).hexdigest()
print(json.dumps({"gaits": digest}), flush=True)
for line in sys.stdin:
    start = time.process_time()
    default = run_trial(DEFAULTS, TrialSettings(), 0)
    default_cpu_s = time.process_time() - start
    start = time.process_time()
    outcomes = [run_trial(params, TrialSettings(), seed) for params, seed in gaits]
    batch_cpu_s = time.process_time() - start
    print(json.dumps({
        "default_cpu_s": default_cpu_s,
        "default_sim_s": default.time_s,
        "default_reason": default.reason,
        "batch_cpu_s": batch_cpu_s,
        "batch_sim_s": sum(o.time_s for o in outcomes),
    }), flush=True)
"""


def git(*args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(REPO), *args], check=True, capture_output=True, text=True
    ).stdout.strip()


class Worker:
    """One code version's process: ``measure()`` runs one repeat and returns its times."""

    def __init__(self, src: Path, n_gaits: int) -> None:
        env = dict(os.environ, PYTHONPATH=str(src))
        batch = (str(n_gaits), str(GAIT_SEED), str(FIRST_BATCH_SEED))
        self.process = subprocess.Popen(
            [sys.executable, "-c", WORKER, *batch],
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        self.gaits = self._read()["gaits"]  # ready: the model is compiled

    def _read(self) -> dict[str, Any]:
        assert self.process.stdout is not None
        line = self.process.stdout.readline()
        if not line:
            raise RuntimeError(f"the worker stopped (exit {self.process.wait()})")
        return json.loads(line)

    def measure(self) -> dict[str, Any]:
        assert self.process.stdin is not None
        self.process.stdin.write("go\n")
        self.process.stdin.flush()
        return self._read()

    def close(self) -> None:
        if self.process.stdin is not None:
            self.process.stdin.close()
        self.process.wait()


def compare(old_src: Path, new_src: Path, repeats: int, batch_size: int) -> dict[str, Any]:
    """Best CPU seconds of each version over ``repeats`` interleaved repeats."""
    workers = {"old": Worker(old_src, batch_size), "new": Worker(new_src, batch_size)}
    runs: dict[str, list[dict[str, Any]]] = {"old": [], "new": []}
    try:
        if workers["old"].gaits != workers["new"].gaits:
            raise RuntimeError("the two versions drew different random gaits")
        for _ in range(repeats):
            for name, worker in workers.items():
                runs[name].append(worker.measure())
    finally:
        for worker in workers.values():
            worker.close()
    best = {
        name: {
            "default_trial_cpu_s": min(r["default_cpu_s"] for r in rs),
            "batch_cpu_s": min(r["batch_cpu_s"] for r in rs),
            "default_trial_sim_s": rs[0]["default_sim_s"],
            "default_trial_reason": rs[0]["default_reason"],
            "batch_sim_s": rs[0]["batch_sim_s"],
            "default_trial_cpu_s_all": [round(r["default_cpu_s"], 4) for r in rs],
        }
        for name, rs in runs.items()
    }
    return best


def checkout(commit: str, where: Path) -> Path:
    """``commit`` as a detached worktree at ``where``; returns its ``src``."""
    git("worktree", "add", "--detach", str(where), commit)
    return where / "src"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", default="9e8b32d", help="the commit to compare against")
    parser.add_argument("--new", default=None, help="a commit instead of this checkout")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--batch", type=int, default=10, help="random P1 gaits")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.repeats < 1 or args.batch < 1:
        parser.error("--repeats and --batch must be at least 1")
    try:
        old_commit = git("rev-parse", "--verify", f"{args.old}^{{commit}}")
        new_commit = git("rev-parse", "--verify", f"{args.new or 'HEAD'}^{{commit}}")
    except subprocess.CalledProcessError as err:
        print(f"error: not a commit: {err.stderr.strip()}", file=sys.stderr)
        return 2
    load_before = os.getloadavg()
    trees: list[Path] = []
    with tempfile.TemporaryDirectory(prefix="cost_before_after_") as tmp:
        try:
            old_src = checkout(old_commit, Path(tmp) / "old")
            trees.append(Path(tmp) / "old")
            if args.new is None:
                new_src = REPO / "src"
                edited = bool(git("status", "--porcelain", "--", "src"))
            else:
                new_src = checkout(new_commit, Path(tmp) / "new")
                trees.append(Path(tmp) / "new")
                edited = False
            best = compare(old_src, new_src, args.repeats, args.batch)
        finally:
            for tree in trees:
                git("worktree", "remove", "--force", str(tree))
    old, new = best["old"], best["new"]
    result = {
        "old_commit": old_commit,
        "new_commit": new_commit,
        "new_has_uncommitted_src_changes": edited,
        "repeats": args.repeats,
        "batch_gaits": args.batch,
        "old": {k: round(v, 4) if isinstance(v, float) else v for k, v in old.items()},
        "new": {k: round(v, 4) if isinstance(v, float) else v for k, v in new.items()},
        "default_trial_ratio": round(new["default_trial_cpu_s"] / old["default_trial_cpu_s"], 3),
        "batch_ratio": round(new["batch_cpu_s"] / old["batch_cpu_s"], 3),
        "load_average": {
            "before": [round(x, 2) for x in load_before],
            "after": [round(x, 2) for x in os.getloadavg()],
        },
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for key, value in result.items():
            print(f"{key:34s} {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
