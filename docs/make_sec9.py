"""The paper's Sec. IX on the stand-in robot: its table and its Fig. 5, from the archives.

    python docs/make_sec9.py                 # re-walk what is missing, write table and plot
    python docs/make_sec9.py --check         # exit 1 if the page differs from the data
    python docs/make_sec9.py --workers 2     # processes for the re-walks (default: 1)

What it runs, as a user would, on a fresh store that imports every archive in
docs/data/sec9/ (written by scripts/sec9.sh): ``gaitopt robot status RUN --json`` (the
run's recommendation and every trial's fitness) and ``gaitopt export --run RUN`` (each
trial's measured top speed and fall). The start gait of every run and the end gait of
every finished one are then walked again on the stand-in (``gaitopt.lab.driver.standin``,
its tracker included), 20 walks each on the same seeds, none of them a seed of a run;
those walks are kept in docs/data/sec9/rewalks.json, so ``--check`` walks nothing.
The page's block between ``<!-- generated: sec9 -->`` and ``<!-- end: sec9 -->`` and
docs/img/sec9-fig5.png are rewritten; tests/report/test_sec9_page.py checks the block.

Definitions (fixed before the first stand-in trial):
- top speed of a gait: the median, over its re-walks that reached the 3 m line, of the
  top speed its track shows; average speed: the median over all its re-walks of
  distance / time (a fall counts with the distance it reached);
- gain: the end gait's top speed over the start gait's, minus 1;
- trials to +30 % (+60 %): the first trial after which the median top speed of the last
  10 recorded trials that reached the line is at least 1.3 (1.6) times the start gait's
  top speed; "-" if no trial does;
- falls spent: recorded trials that ended in a fall (up to the trial where +60 % was
  reached, and over the whole run).

The page's tests (:data:`COMPARISONS`), each fixed before the repeats it needed: the
gains in top speed of one configuration's 10 finished runs against another's 10,
two-sided exact Mann-Whitney U test, alpha 0.05 each (two separate questions, no
correction between them): *A ahead*, *A behind* or *level* (no difference found, not
equivalence); the falls spent over the whole runs are shown beside it, not tested.

- race-cma2 against race-cma, 200 trials each from the hand-tuned gait (fixed before
  their repeats 4 to 10);
- race-cma's 200 trials against the paper's PGRL 2 for 1000, from the hand-tuned gait
  (fixed before PGRL 2's repeats 4 to 10).
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import statistics
import sys
import tempfile
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "docs"))
from make_reproduction import gaitopt  # noqa: E402  (the command line, in this process)

PAGE = ROOT / "docs" / "reproduction.md"
DATA = ROOT / "docs" / "data" / "sec9"
REWALKS = DATA / "rewalks.json"
FIGURE = ROOT / "docs" / "img" / "sec9-fig5.png"
BLOCK = "sec9"
REWALK_SEEDS = 20
REWALK_STREAM = "sec9-rewalk"
WINDOW = 10
"""Trials that reached the line, over which "trials to +30 %" takes its median."""
GAINS = (0.3, 0.6)
PAPER = {"top_start_mps": 0.213, "top_end_mps": 0.340, "trials": 1000}
"""Sec. IX on the real Jupp: 21.3 cm/s at the start, 34.0 after 1000 trials (Table II)."""

CONFIGURATIONS = (
    # (label, run name prefix): the order of the table
    ("PGRL 2, 1000 trials, from the hand-tuned gait (the paper's)", "sec9-pgrl2-"),
    ("race-cma, 200 trials, from the hand-tuned gait", "sec9-race-cma-200-"),
    ("race-cma, 1000 trials, from the hand-tuned gait", "sec9-race-cma-1000-"),
    ("PGRL 2, 1000 trials, from the model's race-cma gait", "sec9-model-pgrl2-"),
    ("race-cma, 200 trials, from the model's race-cma gait", "sec9-model-race-cma-200-"),
    ("race-cma, 1000 trials, from the model's race-cma gait", "sec9-model-race-cma-1000-"),
    ("race-cma, 200 trials, from the group robust's race-cma gait", "sec9-robust-race-cma-200-"),
    ("PGRL 2, 1000 trials, from the group robust's race-cma gait", "sec9-robust-pgrl2-"),
    (
        "race-cma, 1000 trials, from the group robust's race-cma gait",
        "sec9-robust-race-cma-1000-",
    ),
    ("race-cma2, 200 trials, from the hand-tuned gait", "sec9-race-cma2-200-"),
)


@dataclass(frozen=True)
class Comparison:
    """One of the page's tests: configuration A's gains against B's."""

    a: str
    a_prefix: str
    b: str
    b_prefix: str
    setting: str
    """In words, what both sides ran (trials, start)."""


COMPARISONS = (
    Comparison(
        "race-cma2",
        "sec9-race-cma2-200-",
        "race-cma",
        "sec9-race-cma-200-",
        "200 trials each from the hand-tuned gait",
    ),
    Comparison(
        "race-cma (200 trials)",
        "sec9-race-cma-200-",
        "PGRL 2 (1000 trials)",
        "sec9-pgrl2-",
        "from the hand-tuned gait",
    ),
)
COMPARISON_REPEATS = 10
"""The repeats each side is planned to have; the verdict waits for all of them."""
ALPHA = 0.05


@dataclass(frozen=True)
class Trial:
    """One recorded stand-in trial of a run (numbered from 1)."""

    index: int
    fitness: float
    reached: bool
    fell: bool
    top_speed_mps: float | None


@dataclass(frozen=True)
class Run:
    """A stored stand-in run: its start and end gaits and every recorded trial."""

    name: str
    budget_trials: int
    d_exp_m: float
    finished: bool
    start: dict[str, float]
    end: dict[str, float]
    trials: tuple[Trial, ...]


def load_runs(archives: Sequence[Path]) -> list[Run]:
    """Every run of ``archives``, read through a fresh store as a user would."""
    from gaitopt.experiments.opening import open_store
    from gaitopt.lab import session as lab_session
    from gaitopt.params import DEFAULTS, with_overrides

    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        db = str(Path(tmp) / "sec9.sqlite")
        for archive in archives:
            gaitopt("import", str(archive), "--db", db)
        for archive in archives:
            name = archive.name.removesuffix(".jsonl.xz")
            status = json.loads(gaitopt("robot", "status", name, "--db", db, "--json", "--no-plot"))
            csv_path = Path(tmp) / f"{name}.csv"
            gaitopt("export", "--db", db, "--run", name, "--out", str(csv_path))
            with open(csv_path, newline="", encoding="utf-8") as f:
                rows = sorted(csv.DictReader(f), key=lambda r: int(r["trial_index"]))
            trials = tuple(
                Trial(
                    int(r["trial_index"]),
                    float(r["fitness"]),
                    r["reached"] == "True",
                    r["fell"] == "True",
                    float(r["top_speed_mps"]) if r["top_speed_mps"] else None,
                )
                for r in rows
                if r["phase"] == "search"
            )
            with open_store(db, create=False, read_only=True) as store:
                config = lab_session.Session.open(store, name).config
            start = with_overrides(DEFAULTS, dict(config.base)).as_dict()
            runs.append(
                Run(
                    name,
                    int(status["budget_trials"]),
                    float(status["d_exp_m"]),
                    bool(status["finished"]),
                    start,
                    dict(status["policy_params"]),
                    trials,
                )
            )
    return runs


def gait_key(params: dict[str, float], d_exp_m: float) -> str:
    """A gait's name in rewalks.json: its values (rounded to 12 digits) and the distance."""
    values = {k: round(float(v), 12) for k, v in sorted(params.items())}
    return json.dumps({"d_exp_m": d_exp_m, **values})


def rewalk_seeds() -> list[int]:
    """The re-walks' seeds: the same for every gait, from a stream no run uses."""
    from gaitopt.experiments.seeds import trial_seed

    return [trial_seed(0, REWALK_STREAM, 0, i) for i in range(REWALK_SEEDS)]


def walk_once(params: dict[str, float], d_exp_m: float, seed: int) -> dict:
    """One walk of ``params`` over ``d_exp_m`` on the stand-in, measured by its tracker
    (the trial of the configuration ``real`` otherwise)."""
    from gaitopt.experiments import config as cfg
    from gaitopt.lab import driver
    from gaitopt.lab.measurement import from_projection
    from gaitopt.lab.request import make_request
    from gaitopt.lab.track import project
    from gaitopt.params import GaitParams

    trial = cfg.resolve("real").configurations[0].trial.replace(d_exp_m=d_exp_m)
    robot = driver.standin(trial)
    request = make_request(
        run=REWALK_STREAM,
        trial=1,
        attempt=1,
        budget_trials=1,
        params=GaitParams(**params),
        seed=seed,
        d_exp_m=trial.d_exp_m,
        heading_deg=0.0,
        searched=(),
        x=(),
        issued_utc="2026-12-19T00:00:00Z",
    )
    track, fell = robot.simulate(request)
    projection = project(track, heading_deg=0.0, d_exp_m=trial.d_exp_m)
    m = from_projection(projection, fell=fell)
    return {
        "seed": seed,
        "distance_m": m.distance_m,
        "time_s": m.time_s,
        "fell": m.fell,
        "reached": projection.reached,
        "top_speed_mps": m.top_speed_mps,
    }


def _walk_all(args: tuple[dict[str, float], float, list[int]]) -> list[dict]:
    params, d_exp_m, seeds = args
    return [walk_once(params, d_exp_m, s) for s in seeds]


def rewalk(gaits: list[tuple[dict[str, float], float]], known: dict, workers: int) -> dict:
    """``known`` with the walks of every (gait, distance) of ``gaits`` it lacks."""
    seeds = rewalk_seeds()
    todo = {gait_key(*g): g for g in gaits if gait_key(*g) not in known}
    out = dict(known)
    if not todo:
        return out
    print(f"re-walking {len(todo)} gaits x {len(seeds)} walks on the stand-in", file=sys.stderr)
    jobs = [(params, d_exp_m, seeds) for params, d_exp_m in todo.values()]
    with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
        for key, (params, d_exp_m), walks in zip(
            todo, todo.values(), pool.map(_walk_all, jobs), strict=True
        ):
            out[key] = {"params": params, "d_exp_m": d_exp_m, "walks": walks}
    return out


@dataclass(frozen=True)
class Speeds:
    """What the re-walks of one gait show."""

    top_mps: float | None
    average_mps: float
    falls: int
    walks: int


def speeds(entry: dict) -> Speeds:
    walks = entry["walks"]
    tops = [w["top_speed_mps"] for w in walks if w["reached"] and w["top_speed_mps"] is not None]
    return Speeds(
        statistics.median(tops) if tops else None,
        statistics.median(w["distance_m"] / w["time_s"] for w in walks),
        sum(bool(w["fell"]) for w in walks),
        len(walks),
    )


def trials_to(trials: Sequence[Trial], target_mps: float) -> int | None:
    """The first trial after which the median top speed of the last ``WINDOW`` trials that
    reached the line is at least ``target_mps``; None if none."""
    recent: list[float] = []
    for t in trials:
        if t.reached and t.top_speed_mps is not None:
            recent = (recent + [t.top_speed_mps])[-WINDOW:]
            if len(recent) == WINDOW and statistics.median(recent) >= target_mps:
                return t.index
    return None


def falls_until(trials: Sequence[Trial], last: int | None) -> int:
    return sum(t.fell for t in trials if last is None or t.index <= last)


def _cm(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f}"


def run_order(run: Run) -> tuple[str, int]:
    """Runs of a configuration by repeat: ``...-2`` before ``...-10``."""
    head, _, repeat = run.name.rpartition("-")
    return (head, int(repeat)) if repeat.isdigit() else (run.name, 0)


def table(runs: list[Run], walks: dict) -> str:
    """The Markdown table of every run, grouped by configuration, and its summary."""
    head = (
        "| run | trials | start: top / avg cm/s (falls /20) | end: top / avg cm/s (falls /20)"
        " | gain in top speed | trials to +30 % / +60 % | falls spent (to +60 % / all) |"
    )
    lines = [head, "|---" * 7 + "|"]
    summary = []
    compared_gains: dict[str, list[float]] = {}  # by run name prefix
    compared_falls: dict[str, list[int]] = {}
    for label, prefix in CONFIGURATIONS:
        group = sorted((r for r in runs if r.name.startswith(prefix)), key=run_order)
        if not group:
            continue
        lines.append(f"| **{label}** | | | | | | |")
        gains = []
        run_falls = []  # falls spent over each run that has a gain, in the same order
        for r in group:
            s = speeds(walks[gait_key(r.start, r.d_exp_m)])
            e = speeds(walks[gait_key(r.end, r.d_exp_m)]) if r.finished else None
            reach = [trials_to(r.trials, (1 + g) * s.top_mps) if s.top_mps else None for g in GAINS]
            gain = None
            if e is not None and e.top_mps and s.top_mps:
                gain = e.top_mps / s.top_mps - 1
                gains.append(gain)
                run_falls.append(falls_until(r.trials, None))
            state = "" if r.finished else " (running)"
            lines.append(
                "| "
                + " | ".join(
                    [
                        f"{r.name}{state}",
                        f"{len(r.trials)}/{r.budget_trials}",
                        f"{_cm(s.top_mps)} / {_cm(s.average_mps)} ({s.falls})",
                        "-"
                        if e is None
                        else f"{_cm(e.top_mps)} / {_cm(e.average_mps)} ({e.falls})",
                        "-" if gain is None else f"{100 * gain:+.0f} %",
                        " / ".join("-" if n is None else str(n) for n in reach),
                        f"{falls_until(r.trials, reach[1]) if reach[1] else '-'}"
                        f" / {falls_until(r.trials, None)}",
                    ]
                )
                + " |"
            )
        if gains:
            summary.append((label, statistics.median(gains), len(gains), len(group)))
        compared_gains[prefix] = gains
        compared_falls[prefix] = run_falls
    paper_gain = PAPER["top_end_mps"] / PAPER["top_start_mps"] - 1
    lines.append("")
    lines.append(
        f"The paper, on the real Jupp: {_cm(PAPER['top_start_mps'])} cm/s at the start, "
        f"{_cm(PAPER['top_end_mps'])} after {PAPER['trials']} trials of PGRL 2 "
        f"({100 * paper_gain:+.0f} %)."
    )
    for label, gain, n, total in summary:
        lines.append(
            f"- {label}: median gain {100 * gain:+.0f} % over {n} finished run(s) of {total}."
        )
    lines.append("")
    for c in COMPARISONS:
        lines.append(comparison(c, compared_gains, compared_falls))
    return "\n".join(lines)


def comparison(c: Comparison, gains: dict[str, list[float]], falls: dict[str, list[int]]) -> str:
    """The test ``c`` as a sentence: the two sides' median gains and falls spent,
    P(A > B), the exact U test's p and the reading (or what it waits for). ``gains`` and
    ``falls``: per run name prefix, one value per finished run."""
    from gaitopt.report.stats import format_p, mann_whitney_u

    a, b = gains.get(c.a_prefix, []), gains.get(c.b_prefix, [])
    head = f"- **{c.a} against {c.b}** ({c.setting}, gains in top speed, exact U test)"
    if min(len(a), len(b)) < COMPARISON_REPEATS:
        return (
            f"{head}: waiting for {COMPARISON_REPEATS} finished runs a side "
            f"({c.a} {len(a)}, {c.b} {len(b)})."
        )
    t = mann_whitney_u(a, b, name_a=c.a, name_b=c.b, exact=True)
    if t.p_value >= ALPHA:
        reading = "level (no difference found, not equivalence)"
    else:
        reading = f"{c.a} ahead" if t.p_a_beats_b > 0.5 else f"{c.a} behind"

    def side(name: str, prefix: str) -> str:
        median_gain = 100 * statistics.median(gains[prefix])
        return f"{name} {median_gain:+.0f} % (falls spent {statistics.median(falls[prefix]):.0f})"

    return (
        f"{head}, {COMPARISON_REPEATS} runs each, median gain and median falls spent: "
        f"{side(c.a, c.a_prefix)}, {side(c.b, c.b_prefix)}; P({c.a} > {c.b}) = "
        f"{t.p_a_beats_b:.2f}, p = {format_p(t.p_value)}: **{reading}**."
    )


def plot(runs: list[Run], path: Path) -> None:
    """Fig. 5 per configuration: the fitness of every trial that did not end prematurely."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = [(lab, [r for r in runs if r.name.startswith(p)]) for lab, p in CONFIGURATIONS]
    groups = [(lab, g) for lab, g in groups if g]
    cols = 2
    rows = max(1, (len(groups) + cols - 1) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(11, 3.2 * rows), sharey=True, squeeze=False)
    colours = tuple(plt.get_cmap("tab10").colors)  # ten repeats, ten colours
    for ax, (label, group) in zip(axes.flat, groups, strict=False):
        for i, r in enumerate(sorted(group, key=run_order)):
            done = [t for t in r.trials if t.reached]
            ax.scatter(
                [t.index for t in done],
                [t.fitness for t in done],
                s=4,
                color=colours[i % len(colours)],
                label=f"{r.name.rsplit('-', 1)[1]}: {len(done)} of {len(r.trials)} trials",
            )
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("trial")
        ax.set_ylabel("fitness (reached 3 m)")
        ax.legend(
            fontsize=6 if len(group) > 5 else 7,
            markerscale=3,
            title="repeat",
            title_fontsize=7,
            ncol=2 if len(group) > 5 else 1,
        )
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(groups) :]:
        ax.set_visible(False)
    fig.suptitle(
        "Sec. IX on the stand-in robot: every trial that did not end prematurely (cf. Fig. 5)",
        fontsize=10,
    )
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def render(page: str, body: str) -> str:
    start, end = f"<!-- generated: {BLOCK} -->", f"<!-- end: {BLOCK} -->"
    pattern = re.compile(re.escape(start) + r".*?" + re.escape(end), re.S)
    return pattern.sub(lambda _m: f"{start}\n{body}\n{end}", page)


def build(
    *,
    data: Path = DATA,
    page_path: Path = PAGE,
    figure: Path | None = FIGURE,
    check: bool = False,
    workers: int = 1,
) -> int:
    """Re-walk what ``data``'s rewalks.json lacks and rewrite the block of ``page_path``
    and ``figure`` (None: no plot); with ``check``, walk and write nothing: 0 if the page
    is current, else 1."""
    rewalks = data / REWALKS.name
    runs = load_runs(sorted(data.glob("*.jsonl.xz")))
    known = json.loads(rewalks.read_text(encoding="utf-8")) if rewalks.exists() else {}
    gaits = [(r.start, r.d_exp_m) for r in runs]
    gaits += [(r.end, r.d_exp_m) for r in runs if r.finished]
    missing = {gait_key(*g) for g in gaits} - set(known)
    if check and missing:
        print(f"{rewalks}: {len(missing)} gaits not re-walked: run python docs/make_sec9.py")
        return 1
    walks = rewalk(gaits, known, workers)
    page = page_path.read_text(encoding="utf-8")
    new = render(page, table(runs, walks))
    if check:
        if new != page:
            print(f"{page_path} differs from {data}: run python docs/make_sec9.py")
            return 1
        return 0
    rewalks.write_text(json.dumps(walks, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    page_path.write_text(new, encoding="utf-8")
    if figure is not None:
        plot(runs, figure)
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the page is stale")
    parser.add_argument("--workers", type=int, default=1, help="processes for the re-walks")
    args = parser.parse_args()
    return build(check=args.check, workers=args.workers)


if __name__ == "__main__":
    sys.exit(main())
