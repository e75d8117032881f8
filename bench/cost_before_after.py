"""A trial's CPU cost on this code against an older commit's, measured in one run.

    python bench/cost_before_after.py [--old 9e8b32d] [--new . [COMMIT ...]] [--repeats 7]
        [--batch 10] [--json]

Checks ``--old`` (default ``9e8b32d``: the code before the 3.012 ms model, with the 2.008 ms
model and the trial loop as they were) out into a temporary ``git worktree``
(removed afterwards); the new code is this checkout's ``src/`` as it is on disk
(``--new .``, the default) or commits checked out the same way (``--new 1a2b3c4 .``
measures both in the same run). Each version runs in a subprocess of its own
(``PYTHONPATH=<its tree>/src``), which compiles its model and runs a short warm-up
trial outside the timing; then, ``--repeats`` times, in turn (old, new, old, new,
...: one process works while the others wait), each times in its own CPU time
(``time.process_time``) a default 4.5 m trial (``run_trial(DEFAULTS,
TrialDefinition(), 0)``) and a batch of ``--batch`` random P1 gaits (uniform in P1's
box, fixed seeds; each process draws them, and they must agree), and MuJoCo alone
replaying the default trial's recorded controls and pushes (``gaitopt.bench.replay``:
the physics without the loop's Python). It prints each version's best CPU seconds,
the ratios new / old (and ``physics_floor_ratio``: the new replay over the old
trial, the least ratio any trial loop could reach), the simulated seconds of each
version's trials, the load average and the commits. Every setting is each version's
default: the comparison includes whatever changed in between (the model's timestep
as much as the loop).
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

# The worker uses only what both versions have: run_trial, TrialDefinition, DEFAULTS, P1.
WORKER = r"""
import hashlib, json, sys, time
import numpy as np
from gaitopt.bench import record_trial, replay
from gaitopt.params import DEFAULTS, P1
from gaitopt.sim.trial import TrialDefinition, run_trial, shared_robot

n_gaits, gait_seed, first_seed = map(int, sys.argv[1:4])
units = np.random.default_rng(gait_seed).uniform(0.0, 1.0, (n_gaits, P1.n_dims))
gaits = [(P1.to_physical(u, DEFAULTS), first_seed + i) for i, u in enumerate(units)]
shared_robot()  # compile the model outside the timing
run_trial(DEFAULTS, TrialDefinition(d_exp_m=100.0, time_limit_s=1.0), 0)  # warm-up
records = record_trial(TrialDefinition(), 0)  # the default trial's controls and pushes
digest = hashlib.sha256(repr((P1.names, units.tolist())).encode()).hexdigest()
print(json.dumps({"gaits": digest}), flush=True)
for line in sys.stdin:
    start = time.process_time()
    default = run_trial(DEFAULTS, TrialDefinition(), 0)
    default_cpu_s = time.process_time() - start
    start = time.process_time()
    outcomes = [run_trial(params, TrialDefinition(), seed) for params, seed in gaits]
    batch_cpu_s = time.process_time() - start
    replay_cpu_s = replay(records, TrialDefinition(), 0)[0]  # CPU time, mj_step alone
    print(json.dumps({
        "default_cpu_s": default_cpu_s,
        "default_sim_s": default.time_s,
        "default_reason": default.reason,
        "batch_cpu_s": batch_cpu_s,
        "replay_cpu_s": replay_cpu_s,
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


def compare(sources: dict[str, Path], repeats: int, batch_size: int) -> dict[str, Any]:
    """Each version's best CPU seconds over ``repeats`` interleaved repeats.

    ``sources``: label -> that version's ``src`` folder; the first is the old one.
    """
    workers: dict[str, Worker] = {}
    runs: dict[str, list[dict[str, Any]]] = {label: [] for label in sources}
    try:
        for label, src in sources.items():
            workers[label] = Worker(src, batch_size)
        if len({worker.gaits for worker in workers.values()}) != 1:
            raise RuntimeError("the versions drew different random gaits")
        for _ in range(repeats):
            for label, worker in workers.items():
                runs[label].append(worker.measure())
    finally:
        for worker in workers.values():
            worker.close()
    return {
        label: {
            "default_trial_cpu_s": round(min(r["default_cpu_s"] for r in rs), 4),
            "batch_cpu_s": round(min(r["batch_cpu_s"] for r in rs), 4),
            "default_replay_cpu_s": round(min(r["replay_cpu_s"] for r in rs), 4),
            "default_trial_sim_s": rs[0]["default_sim_s"],
            "default_trial_reason": rs[0]["default_reason"],
            "batch_sim_s": round(rs[0]["batch_sim_s"], 4),
            "default_trial_cpu_s_each": [round(r["default_cpu_s"], 4) for r in rs],
        }
        for label, rs in runs.items()
    }


def checkout(commit: str, where: Path) -> Path:
    """``commit`` as a detached worktree at ``where``; returns its ``src``."""
    git("worktree", "add", "--detach", str(where), commit)
    return where / "src"


THIS_CHECKOUT = "."


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", default="9e8b32d", help="the commit to compare against")
    parser.add_argument(
        "--new",
        nargs="+",
        default=[THIS_CHECKOUT],
        help="the versions to compare with it: commits, or '.' for this checkout's src/ "
        "as it is on disk (the default); several are measured in the same run",
    )
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--batch", type=int, default=10, help="random P1 gaits")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.repeats < 1 or args.batch < 1:
        parser.error("--repeats and --batch must be at least 1")
    labels = [args.old, *args.new]
    if len(set(labels)) != len(labels):
        parser.error("each version may be named only once")
    commits: dict[str, str] = {}
    for label in labels:
        revision = "HEAD" if label == THIS_CHECKOUT else label
        try:
            commits[label] = git("rev-parse", "--verify", "--quiet", f"{revision}^{{commit}}")
        except subprocess.CalledProcessError:
            print(f"error: {label!r} is not a commit of {REPO}", file=sys.stderr)
            return 2
    load_before = os.getloadavg()
    trees: list[Path] = []
    with tempfile.TemporaryDirectory(prefix="cost_before_after_") as tmp:
        try:
            sources: dict[str, Path] = {}
            for i, label in enumerate(labels):
                if label == THIS_CHECKOUT:
                    sources[label] = REPO / "src"
                    continue
                tree = Path(tmp) / f"v{i}"
                sources[label] = checkout(commits[label], tree)
                trees.append(tree)
            best = compare(sources, args.repeats, args.batch)
        finally:
            for tree in trees:
                git("worktree", "remove", "--force", str(tree))
    old = best[args.old] | {"commit": commits[args.old]}
    new = []
    for label in args.new:
        b = best[label]
        new.append(
            {"version": label, "commit": commits[label]}
            | (
                {"uncommitted_src_changes": bool(git("status", "--porcelain", "--", "src"))}
                if label == THIS_CHECKOUT
                else {}
            )
            | b
            | {
                "default_trial_ratio": round(
                    b["default_trial_cpu_s"] / old["default_trial_cpu_s"], 3
                ),
                "batch_ratio": round(b["batch_cpu_s"] / old["batch_cpu_s"], 3),
                # the default trial's physics alone against the old trial: the least
                # default_trial_ratio any trial loop could reach on this model
                "physics_floor_ratio": round(
                    b["default_replay_cpu_s"] / old["default_trial_cpu_s"], 3
                ),
            }
        )
    result = {
        "old": old,
        "new": new,
        "repeats": args.repeats,
        "batch_gaits": args.batch,
        "load_average": {
            "before": [round(x, 2) for x in load_before],
            "after": [round(x, 2) for x in os.getloadavg()],
        },
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"old {args.old} ({commits[args.old][:10]}): {_summary(old)}")
        for n in new:
            print(
                f"new {n['version']} ({n['commit'][:10]}): {_summary(n)}; "
                f"ratio new/old: default trial {n['default_trial_ratio']}, "
                f"batch {n['batch_ratio']}"
            )
        print(f"load average {result['load_average']}")
    return 0


def _summary(version: dict[str, Any]) -> str:
    return (
        f"default trial {version['default_trial_cpu_s']} CPU s "
        f"({version['default_trial_sim_s']:.2f} s simulated, {version['default_trial_reason']}), "
        f"batch {version['batch_cpu_s']} CPU s ({version['batch_sim_s']:.1f} s simulated)"
    )


if __name__ == "__main__":
    sys.exit(main())
