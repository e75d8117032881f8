"""race-cma's sigma0 at 1000 trials on the gait: 0.03 (group tuning) against 0.05.

    python bench/race_cma_sigma_gait.py --db DB

Reads a store that holds the group ``tuning`` (``gaitopt experiment tuning``, then
``gaitopt reevaluate --group tuning``) and the default race-cma's runs at 1000
trials (``race-cma`` of ``peers`` and ``confirm-race-cma`` of ``confirm``; a store
restored from docs/data/study/ holds them). For each run it prints the episode
values (the mean of the R re-evaluations of each episode's recommendation, as the
team's table and the ``confirm`` group judge a method), their median and quartiles,
and the falls in those re-evaluations; then one two-sided Mann-Whitney U test of
sigma0 = 0.03 against the default's episodes of both runs pooled (the same code,
problem and protocol; other seeds). Nothing is timed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from gaitopt.experiments import reevaluate
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.store import StoreError
from gaitopt.report import stats
from gaitopt.report import team as teams

AT_TRIALS = 1000
CANDIDATE = "race-cma-sigma003"
DEFAULTS = ("race-cma", "confirm-race-cma")


def summary(values: np.ndarray) -> str:
    """'median [25 %, 75 %]' of ``values`` (shape (n,)), three decimals."""
    q25, q50, q75 = np.percentile(values, [25, 50, 75])
    return f"{q50:.3f} [{q25:.3f}, {q75:.3f}]"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--db", type=Path, required=True, help="the study's SQLite store")
    args = ap.parse_args(argv)
    if not args.db.is_file():
        print(f"--db {args.db}: no such file", file=sys.stderr)
        return 2

    values: dict[str, np.ndarray] = {}
    rows_out = []
    try:
        with open_store(args.db, read_only=True) as store:
            for run in (CANDIDATE, *DEFAULTS):
                identity = store.run_identity(run)
                if identity is None:
                    print(f"{args.db}: no run {run!r} stored", file=sys.stderr)
                    return 2
                rows = reevaluate.reevaluated(store, run, reevaluate.RECOMMENDED, AT_TRIALS)
                if not rows:
                    print(
                        f"{args.db}: {run!r} has no re-evaluated recommendations at "
                        f"{AT_TRIALS} trials (gaitopt reevaluate)",
                        file=sys.stderr,
                    )
                    return 2
                v = np.asarray(teams.episode_values(reevaluate.RECOMMENDED, rows))
                sigma0 = dict(identity["optimizer"]["settings"]).get("sigma0")
                values[run] = v
                falls = sum(r.fell for r in rows)
                rows_out.append(
                    f"| {run} | {sigma0 if sigma0 is not None else '0.05 (default)'} | "
                    f"{v.size} | {summary(v)} | {falls} of {len(rows)} |"
                )
    except StoreError as exc:
        print(str(exc), file=sys.stderr)
        return 2

    print(f"race-cma at {AT_TRIALS} trials on P1: episode values (mean of R re-evaluations)\n")
    print("| run | sigma0 | episodes | median [25 %, 75 %] | falls in the re-evaluations |")
    print("|---|---|---|---|---|")
    print("\n".join(rows_out))
    default = np.concatenate([values[r] for r in DEFAULTS])
    print(f"| {' + '.join(DEFAULTS)} | 0.05 (default) | {default.size} | {summary(default)} | |")
    t = stats.mann_whitney_u(
        values[CANDIDATE], default, name_a="sigma0 0.03", name_b="sigma0 0.05", exact=True
    )
    print(
        f"\nU test, sigma0 0.03 against 0.05 (two-sided): P(A > B) = {t.p_a_beats_b:.2f}, "
        f"p = {stats.format_p(t.p_value)}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
