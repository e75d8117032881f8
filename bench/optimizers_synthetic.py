"""The synthetic table: median noise-free value of each optimiser's recommendation.

Every configuration runs ``--trials`` trials on each synthetic problem for
``--seeds`` seeds from ``--first-seed`` (default 0 .. 19; tuning used 100 ..), in
this one process (serial: the machine is shared). A configuration is
``METHOD[:PRESET][,KEY=VALUE...]``, e.g. ``pgrl:pgrl2,eta_unit=box``.

    python bench/optimizers_synthetic.py --out runs/bench.jsonl

Prints one markdown table: rows = configurations, columns = problems, cells =
median [25 %, 75 %] of the noise-free value of the final recommendation, and a
first row with the noise-free value of the start vector.

    python bench/optimizers_synthetic.py --table runs/a.jsonl runs/b.jsonl

prints the same table from the JSON lines of earlier runs (one table per trial
budget and dimension found in them) without running anything, with the tables of
how far each recommendation's own estimate lies from its noise-free value, and, for
an optimiser that gives a standard error, how often the noise-free value lies
within 1.96 of them.

    python bench/optimizers_synthetic.py --shard 0/2 --out runs/a.jsonl --skip runs/b.jsonl &
    python bench/optimizers_synthetic.py --shard 1/2 --out runs/b.jsonl --skip runs/a.jsonl &

splits the runs over two processes (the i-th run, in the order configuration,
dimension, problem, seed, goes to shard i mod 2), each skipping the runs already in
either file: one core each, evenly loaded whatever each problem costs. Each prints
its shard's table; ``--table`` on both files gives the whole one.

    python bench/optimizers_synthetic.py --dim 4 8 16 --problems cliff-ellipse --out runs/h.jsonl
    python bench/optimizers_synthetic.py --table runs/h.jsonl --versus race-cma --peers cmaes

runs every configuration at each ``--dim`` (order: configuration, dimension,
problem, seed), and prints one table per dimension and trial budget; with
``--versus`` it prints instead one table of NAME against the peer of highest median
(from ``--peers``, default every other configuration) on each problem, dimension
and budget: the two medians, P(NAME > peer), and a two-sided Mann-Whitney U test
over the seeds (exact where nothing ties and the seeds are at most 20 a side, the
normal approximation otherwise). A ``--table`` file may be xz-compressed
(``.xz``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from gaitopt.optim import registry
from gaitopt.optim.evaluate import optimize_problem, read_records
from gaitopt.optim.problems import held_out_names, make_problem, problem_names
from gaitopt.report import stats

DEFAULT_CONFIGS = [
    "random",
    "pgrl:pgrl",
    "pgrl:pgrl-ss",
    "pgrl:pgrl-as",
    "pgrl:pgrl1",
    "pgrl:pgrl2",
    "pso:pso1",
    "pso:pso2",
    "cmaes",
    "nevergrad",
    "optuna-tpe",
    "optuna-gp",
    "race-cma",
]


def parse_config(text: str) -> tuple[str, str | None, dict[str, object]]:
    """``METHOD[:PRESET][,KEY=VALUE...]`` -> (method, preset, settings)."""
    head, *pairs = text.split(",")
    method, _, preset = head.partition(":")
    settings: dict[str, object] = {}
    for pair in pairs:
        key, _, raw = pair.partition("=")
        try:
            settings[key] = json.loads(raw)
        except json.JSONDecodeError:
            settings[key] = raw
    return method, preset or None, settings


def format_table(records: list[dict], problems: list[str] | None = None) -> str:
    """The markdown table of the JSON-line ``records`` of one trial budget.

    Rows in the order configurations first appear; a problem column only where
    ``problems`` names it (default: every problem in the records, in order). A cell
    with fewer seeds than the table's (a bench still running) says how many it has.
    """
    problems = problems or list(dict.fromkeys(r["problem"] for r in records))
    configs = list(dict.fromkeys(r["config"] for r in records))
    values: dict[tuple[str, str], list[float]] = {}
    seconds: dict[str, list[float]] = {}
    start: dict[str, float] = {}
    for r in records:
        values.setdefault((r["config"], r["problem"]), []).append(r["best_value"])
        seconds.setdefault(r["config"], []).append(r["seconds"])
        start[r["problem"]] = r["start_value"]
    trials = ", ".join(str(t) for t in sorted({r["trials"] for r in records}))
    dims = ", ".join(str(d) for d in sorted({r["dim"] for r in records}))
    seeds = sorted({r["seed"] for r in records})
    lines = [
        f"N = {dims}, {trials} trials, seeds "
        f"{seeds[0]}..{seeds[-1]} ({len(seeds)}); median [25 %, 75 %] of the noise-free "
        "value of the recommendation\n",
        "| configuration | " + " | ".join(problems) + " | s/run |",
        "|---" * (len(problems) + 2) + "|",
        "| start vector x_init (noise-free) | "
        + " | ".join(f"{start[p]:.3g}" if p in start else "-" for p in problems)
        + " | - |",
    ]
    for config in configs:
        cells = []
        for problem in problems:
            v = values.get((config, problem))
            if not v:
                cells.append("not run")
                continue
            q25, q50, q75 = np.percentile(v, [25, 50, 75])
            partly = f" ({len(v)} of {len(seeds)} seeds)" if len(v) < len(seeds) else ""
            cells.append(f"{q50:.3g} [{q25:.3g}, {q75:.3g}]{partly}")
        lines.append(
            f"| {config} | " + " | ".join(cells) + f" | {float(np.mean(seconds[config])):.2g} |"
        )
    return "\n".join(lines)


def problem_table(
    records: list[dict],
    cell: Callable[[list[dict]], str],
    problems: list[str] | None = None,
    configs: list[str] | None = None,
) -> str:
    """A markdown table: a row per configuration (default: every one, in the order they
    first appear), a column per problem, each cell ``cell`` of the records of that
    configuration and problem ("not run" where there are none)."""
    problems = problems or list(dict.fromkeys(r["problem"] for r in records))
    if configs is None:
        configs = list(dict.fromkeys(r["config"] for r in records))
    lines = [
        "| configuration | " + " | ".join(problems) + " |",
        "|---" * (len(problems) + 1) + "|",
    ]
    for config in configs:
        cells = []
        for problem in problems:
            runs = [r for r in records if r["config"] == config and r["problem"] == problem]
            cells.append(cell(runs) if runs else "not run")
        lines.append(f"| {config} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def trust_cell(runs: list[dict]) -> str:
    """The median of (estimate - noise-free value) over the seeds (positive: the
    optimiser promises more than the vector gives) and, after ``n``, the median number
    of trials the estimate rests on; ``k/20 never run`` counts the recommendations with
    no trial of their own (no estimate at all)."""
    known = [r for r in runs if r["mean_value"] is not None and r["n_samples"] > 0]
    never = len(runs) - len(known)
    if not known:
        return f"{never}/{len(runs)} never run"
    err = np.median([r["mean_value"] - r["best_value"] for r in known])
    n = np.median([r["n_samples"] for r in known])
    return f"{err:+.2g}, n {n:.0f}" + (f", {never}/{len(runs)} never run" if never else "")


def format_trust_table(records: list[dict], problems: list[str] | None = None) -> str:
    """How far each recommendation's own estimate lies from its noise-free value
    (:func:`trust_cell` per configuration and problem)."""
    return problem_table(records, trust_cell, problems)


def protocol_cell(runs: list[dict]) -> str:
    """The median noise-free value of the recommendation / the median noise-free value
    of the K = 10 distinct vectors of best plain mean (``top_k_values``), over the
    seeds; "-" where the records predate ``top_k_values``."""
    if any("top_k_values" not in r for r in runs):
        return "-"
    rec = np.median([r["best_value"] for r in runs])
    top = np.median([v for r in runs for v in r["top_k_values"]])
    return f"{rec:.3g} / {top:.3g}"


def format_protocol_table(records: list[dict], problems: list[str] | None = None) -> str:
    """The recommendation against what the paper's protocol would re-evaluate
    (:func:`protocol_cell` per configuration and problem)."""
    return problem_table(records, protocol_cell, problems)


EXACT = 1e-9
"""An estimate this close to the noise-free value (relative to max(1, |value|)) is
exact: a noise-free problem, where the standard error is rounding."""


def calibration_cell(runs: list[dict]) -> str:
    """How often the noise-free value lies within the estimate +- 1.96 standard errors,
    and the median z = (estimate - noise-free value) / standard error, over ``runs``.

    "exact" where every estimate equals its noise-free value (a noise-free problem);
    "-" where no run gives a standard error.
    """
    known = [r for r in runs if r.get("std_error") is not None and r["mean_value"] is not None]
    if not known:
        return "-"
    err = [r["mean_value"] - r["best_value"] for r in known]
    if all(
        abs(e) <= EXACT * max(1.0, abs(r["best_value"])) for e, r in zip(err, known, strict=True)
    ):
        return "exact"
    z = [
        e / r["std_error"] if r["std_error"] > 0 else np.inf * np.sign(e)
        for e, r in zip(err, known, strict=True)
    ]
    inside = sum(abs(v) <= 1.96 for v in z)
    return f"{inside}/{len(known)}, z {float(np.median(z)):+.2f}"


def format_calibration_table(records: list[dict], problems: list[str] | None = None) -> str:
    """Whether the optimisers that give a standard error (``race-cma``) are as sure as
    they say: :func:`calibration_cell` per problem, only for the configurations whose
    records carry a standard error. An honest error puts the noise-free value inside
    the 95 % interval in about 19 of 20 seeds, with z near 0 (positive: the estimate
    is optimistic)."""
    configs = [
        c
        for c in dict.fromkeys(r["config"] for r in records)
        if any(r.get("std_error") is not None for r in records if r["config"] == c)
    ]
    return problem_table(records, calibration_cell, problems, configs)


ALPHA = 0.05
"""Two-sided level of :func:`format_versus_table`'s verdicts."""


def versus_row(
    records: list[dict], name: str, peers: list[str] | None, problem: str
) -> list[str] | None:
    """One problem's row of :func:`format_versus_table` (None where ``name`` or every
    peer lacks runs of it): the problem, the noise-free value of its start vector,
    ``name``'s median [25 %, 75 %], the best peer
    (highest median, then highest mean) and its median, P(name > peer), the two-sided
    U test's p with "exact" or "normal", and the verdict (ahead / behind where
    p < :data:`ALPHA`, level otherwise)."""
    by_config: dict[str, list[float]] = {}
    for r in records:
        if r["problem"] == problem:
            by_config.setdefault(r["config"], []).append(r["best_value"])
    mine = by_config.pop(name, None)
    others = {c: v for c, v in by_config.items() if peers is None or c in peers}
    if not mine or not others:
        return None
    best = max(others, key=lambda c: (float(np.median(others[c])), float(np.mean(others[c]))))
    test = stats.mann_whitney_u(mine, others[best], name_a=name, name_b=best, exact=True)
    pooled = [*mine, *others[best]]
    exact = len(set(pooled)) == len(pooled) and test.n_a * test.n_b <= stats.EXACT_MAX_PAIRS
    if test.p_value >= ALPHA:
        verdict = "level"
    else:
        verdict = "ahead" if test.p_a_beats_b > 0.5 else "behind"
    q25, q50, q75 = np.percentile(mine, [25, 50, 75])
    start = next((r.get("start_value") for r in records if r["problem"] == problem), None)
    return [
        problem,
        "-" if start is None else f"{start:.3g}",
        f"{q50:.3g} [{q25:.3g}, {q75:.3g}]",
        f"{best} {float(np.median(others[best])):.3g}",
        f"{test.p_a_beats_b:.2f}",
        f"{stats.format_p(test.p_value)} ({'exact' if exact else 'normal'})",
        verdict,
    ]


def format_versus_table(
    records: list[dict],
    name: str,
    peers: list[str] | None = None,
    problems: list[str] | None = None,
) -> str:
    """``name`` against the best of ``peers`` (default: every other configuration in
    ``records``): a row per trial budget, dimension and problem (:func:`versus_row`,
    in that order); the best peer is picked by median in each row, so a different
    one may lead each."""
    problems = problems or list(dict.fromkeys(r["problem"] for r in records))
    lines = [
        f"| trials | N | problem | start | {name} | best peer, median | P({name} > peer) "
        f"| p | {name} is |",
        "|---" * 9 + "|",
    ]
    for trials, dim in sorted({(r["trials"], r["dim"]) for r in records}):
        group = [r for r in records if r["trials"] == trials and r["dim"] == dim]
        for problem in problems:
            row = versus_row(group, name, peers, problem)
            if row is not None:
                lines.append(f"| {trials} | {dim} | " + " | ".join(row) + " |")
    return "\n".join(lines)


def positive_int(text: str) -> int:
    """An integer >= 1, for ``--dim``."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def stored_runs(path: Path, *, repair: bool = True) -> dict[tuple[str, str, int, int, int], dict]:
    """The runs already in the JSON lines of ``path`` by (config, problem, dim, trials,
    seed); {} if it does not exist. A run is a pure function of these, so a bench
    stopped part way resumes by skipping them. A last line cut by the stop is dropped,
    and with ``repair`` cut off the file, so that the next run appends after it (leave
    ``repair`` off for a file another process may be writing)."""
    if not path.exists():
        return {}
    text = path.read_text()
    if text and not text.endswith("\n"):  # cut mid-line: drop the part, append after it
        text = text[: text.rfind("\n") + 1]
        if repair:
            path.write_text(text)
    found = {}
    for line in text.splitlines():
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            continue
        found[(r["config"], r["problem"], r["dim"], r["trials"], r["seed"])] = r
    return found


def shard(text: str) -> tuple[int, int]:
    """``I/N`` (0 <= I < N) -> (I, N), for ``--shard``."""
    try:
        i, n = (int(part) for part in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected I/N such as 0/2, got {text!r}") from None
    if not 0 <= i < n:
        raise argparse.ArgumentTypeError(f"expected 0 <= I < N, got {text!r}")
    return i, n


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--problems",
        nargs="+",
        default=None,
        help="default: all but the four held-out suites (never for tuning: name them to run them)",
    )
    ap.add_argument("--configs", nargs="+", default=DEFAULT_CONFIGS)
    ap.add_argument(
        "--dim", type=positive_int, nargs="+", default=[8], help="one or more dimensions N"
    )
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=20, help="how many seeds")
    ap.add_argument(
        "--first-seed", type=int, default=0, help="seeds FIRST .. FIRST+SEEDS-1 (tuning: 100)"
    )
    ap.add_argument(
        "--out",
        type=Path,
        help="write every run's result here (JSON lines); runs already in it are not run again",
    )
    ap.add_argument(
        "--skip",
        type=Path,
        nargs="+",
        default=[],
        help="runs already in these JSON-line files (another shard's --out) are not run again",
    )
    ap.add_argument(
        "--shard",
        type=shard,
        default=(0, 1),
        metavar="I/N",
        help="run only the i-th runs with i mod N = I (order: configuration, dim, problem, seed)",
    )
    ap.add_argument(
        "--table",
        type=Path,
        nargs="+",
        help="only print the tables of these JSON-line files (.xz: compressed)",
    )
    ap.add_argument(
        "--versus",
        metavar="NAME",
        help="with --table: only NAME against the best peer on each problem (U tests)",
    )
    ap.add_argument(
        "--peers",
        nargs="+",
        metavar="CONFIG",
        help="with --versus: the configurations it is compared with (default: every other)",
    )
    args = ap.parse_args(argv)

    if args.table:
        for f in args.table:
            if not f.exists():
                print(f"error: no such file: {f}", file=sys.stderr)
                return 2
        records = [r for f in args.table for r in read_records(f)]
        configs = {r["config"] for r in records}
        for name in [args.versus, *(args.peers or [])] if args.versus else []:
            if name not in configs:
                print(f"error: {name}: no runs of it in the files", file=sys.stderr)
                return 2
        if args.versus:
            seeds = sorted({r["seed"] for r in records})
            print(
                f"{args.versus} against the best peer by median, seeds {seeds[0]}..{seeds[-1]} "
                f"({len(seeds)}): median [25 %, 75 %] of the noise-free value of the "
                "recommendation, two-sided U test over the seeds\n"
            )
            print(format_versus_table(records, args.versus, args.peers, args.problems))
            return 0
        groups = sorted({(r["dim"], r["trials"]) for r in records})
        for dim, trials in groups:
            of_budget = [r for r in records if r["trials"] == trials and r["dim"] == dim]
            print(format_table(of_budget, args.problems))
            print(
                f"\nEstimate minus noise-free value of the recommendation, N = {dim}, {trials} "
                "trials:\n"
            )
            print(format_trust_table(of_budget, args.problems))
            if all("top_k_values" in r for r in of_budget):
                print(
                    "\nRecommendation / the paper's protocol's top 10 by mean, "
                    f"N = {dim}, {trials} trials:\n"
                )
                print(format_protocol_table(of_budget, args.problems))
            if any(r.get("std_error") is not None for r in of_budget):
                print(
                    "\nNoise-free value within the estimate +- 1.96 standard errors (of the "
                    f"seeds), and the median z, N = {dim}, {trials} trials:\n"
                )
                print(format_calibration_table(of_budget, args.problems))
            print()
        return 0

    held_out = set(held_out_names())
    problems = args.problems or [p for p in problem_names() if p not in held_out]
    problem = None
    try:  # every name and setting checked before the first run, not an hour into it
        for problem in problems:
            make_problem(problem, 2)
        problem = None
        for config in args.configs:
            method, preset, settings = parse_config(config)
            registry.create(method, n_dims=2, budget=10, seed=0, preset=preset, **settings)
    except (ValueError, TypeError) as exc:
        where = f"--problems {problem}" if problem else f"--configs {config}"
        print(f"error: {where}: {exc}", file=sys.stderr)
        return 2
    records = []
    done = {}
    for other in args.skip:
        done.update(stored_runs(other, repair=False))
    if args.out:
        done.update(stored_runs(args.out))
    out = args.out.open("a") if args.out else None
    mine, of = args.shard
    index = -1
    runs = [
        (config, dim, problem)
        for config in args.configs
        for dim in args.dim
        for problem in problems
    ]
    for config, dim, problem in runs:
        method, preset, settings = parse_config(config)
        values = []
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            index += 1
            if index % of != mine:
                continue
            key = (config, problem, dim, args.trials, seed)
            if key in done:  # run before into --out: read back, not run again
                records.append(done[key])
                values.append(done[key]["best_value"])
                continue
            res = optimize_problem(
                problem,
                n_dims=dim,
                method=method,
                trials=args.trials,
                seed=seed,
                preset=preset,
                **settings,
            )
            assert res["trials"] == args.trials, res
            values.append(res["best_value"])
            records.append({"config": config, **res})
            if out:
                out.write(json.dumps(records[-1]) + "\n")
                out.flush()
            print(
                f"#   {time.strftime('%H:%M:%S')} {config} {problem} N {dim} seed {seed}: "
                f"{res['best_value']:.4g} in {res['seconds']:.0f} s",
                file=sys.stderr,
                flush=True,
            )
        if values:  # none where the shard holds none of this problem's seeds
            print(
                f"# {time.strftime('%H:%M:%S')} {config} {problem} N {dim}: "
                f"median {np.median(values):.4g}",
                file=sys.stderr,
                flush=True,
            )
    for dim in args.dim:
        print(format_table([r for r in records if r["dim"] == dim], problems))
    return 0


if __name__ == "__main__":
    sys.exit(main())
