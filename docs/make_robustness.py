"""Write the generated tables of docs/robustness.md from the committed stress results.

    python docs/make_robustness.py           # the page's tables from docs/data/robust/*.json
    python docs/make_robustness.py --check   # exit 1 if the page differs from the data
    python docs/make_robustness.py --figure  # docs/img/robust-group.png as well

Each ``docs/data/robust/NAME.json`` is what ``gaitopt stress --out`` wrote; its table
replaces the page's block between ``<!-- generated: NAME -->`` and ``<!-- end: NAME
-->``. Gaits named ``RUN eN`` (a run's episodes) are summarised per run: the range of
their falls over the episodes, how many episodes fell in at most 2 of 20 walks, and
the median of their speed as a multiple of the hand-tuned gait's in the same
condition. A block between ``<!-- goal: NAME -->`` and ``<!-- end goal: NAME -->``
gets the goal's verdict per run and the episode-level tests of the robust runs against
the runs with the paper's objective (:func:`goal_table`).
tests/report/test_robustness_page.py checks that the page is current. ``--figure``
draws the group's trade-off (:func:`draw_group`) from stress-200.json and
stress-1000.json (docs/make_all_images.py runs it as the job ``robustness``).
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "robustness.md"
DATA = ROOT / "docs" / "data" / "robust"
FIGURE = ROOT / "docs" / "img" / "robust-group.png"
GROUP_READINGS = {"stress-200": "after 200 trials", "stress-1000": "after 1000 trials"}
"""The group robust's stress results, one panel each in the figure (those that exist)."""
HAND_TUNED = "hand-tuned"
SAFE_FALLS = 2
"""The goal's bound: at most 2 falls in 20 walks."""
NOMINAL = "model"
GOAL_CONDITIONS = (
    "model",
    "pushes 2x",
    "payload 0.1 kg",
    "servos 20% weaker",
    "gear play 2 deg",
    "friction 0.5",
    "robot B",
)
"""The goal's family: each difference up to its bound, and robot B (all but the pushes
at once). Pushes 3.3x and robot B with pushes 2x lie beyond it. On a team's robot the
payload is the same share of its mass, and its condition is named for it
(``payload 0.24 kg`` on kid-big): :func:`in_goal`."""
NOMINAL_RATIO = 1.6
"""The goal: on the model, at least 1.6 times the hand-tuned gait's speed."""
CONDITION_RATIO = 1.4
"""... and in every condition of the family at least 1.4 times its speed there."""
PAIRS = (
    ("race-cma-robust", "race-cma"),
    ("race-cma-robust-step", "race-cma"),
    ("pgrl2-robust", "pgrl2"),
    ("kid-race-cma-robust", "kid-race-cma"),
)
"""Robust objective against the paper's objective, same method: the group's tests."""


def in_goal(condition: str) -> bool:
    """Whether a ladder's condition is one of the goal's family (:data:`GOAL_CONDITIONS`,
    a payload of any size: the ladder's, in proportion to the robot)."""
    return condition in GOAL_CONDITIONS or re.fullmatch(r"payload [\d.]+ kg", condition) is not None


def _group(gait: str) -> str:
    """``race-cma e3`` -> ``race-cma``; ``race-cma e3 @200`` -> ``race-cma @200``."""
    match = re.fullmatch(r"(.+) e\d+( @\d+)?", gait)
    return gait if match is None else match.group(1) + (match.group(2) or "")


def table(result: dict) -> str:
    """The Markdown table of one stress result (``gaitopt stress --out``)."""
    cells = result["cells"]
    conditions = list(dict.fromkeys(c["condition"] for c in cells))
    groups = list(dict.fromkeys(_group(c["gait"]) for c in cells))
    by: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for c in cells:
        by[(c["condition"], _group(c["gait"]))].append(c)
    walks = cells[0]["walks"]
    head = ["condition"]
    for g in groups:
        n = len(by[(conditions[0], g)])
        head.append(g if n == 1 else f"{g} ({n} episodes)")
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for condition in conditions:
        reference = by[(condition, HAND_TUNED)]
        ref_speed = reference[0]["median_speed_mps"] if reference else None
        row = [condition]
        for g in groups:
            group = by[(condition, g)]
            falls = [c["falls"] for c in group]
            speeds = [c["median_speed_mps"] for c in group]
            if len(group) == 1:
                text = f"{falls[0]}/{walks}, {100 * speeds[0]:.1f} cm/s"
            else:
                safe = sum(f <= SAFE_FALLS for f in falls)
                text = (
                    f"{min(falls)} to {max(falls)}/{walks} (median {statistics.median(falls):g}; "
                    f"{safe} at <= {SAFE_FALLS}), {100 * statistics.median(speeds):.1f} cm/s"
                )
            if ref_speed and g != HAND_TUNED:
                ratios = [s / ref_speed for s in speeds]
                text += f", {statistics.median(ratios):.2f}x"
            row.append(text)
        lines.append("| " + " | ".join(row) + " |")
    seeds = result["seeds"]
    lines.append("")
    lines.append(
        f"Walks of {result['d_exp_m']:g} m, seeds {seeds[0]} to {seeds[1]} for every gait. "
        "Per run: the range of falls over its episodes' recommendations, their median, and "
        f"how many episodes fell in at most {SAFE_FALLS} walks; the median over episodes of "
        "the median average speed, and of its ratio to the hand-tuned gait's in the same "
        "condition."
    )
    return "\n".join(lines)


def _episodes(result: dict) -> dict[str, dict[str, dict[str, dict]]]:
    """{run: {episode gait: {condition: cell}}}; the hand-tuned gait under its own name."""
    out: dict[str, dict[str, dict[str, dict]]] = defaultdict(lambda: defaultdict(dict))
    for c in result["cells"]:
        out[_group(c["gait"])][c["gait"]][c["condition"]] = c
    return out


def meets_goal(cells: dict[str, dict], reference: dict[str, dict]) -> dict[str, bool]:
    """Which parts of the goal one gait meets: its ``cells`` and the hand-tuned gait's,
    by condition. Keys: ``speed`` (nominal), ``falls``, ``speed in each``, ``all``."""
    speed = (
        cells[NOMINAL]["median_speed_mps"] >= NOMINAL_RATIO * reference[NOMINAL]["median_speed_mps"]
    )
    family = [c for c in cells if in_goal(c)]
    falls = all(cells[c]["falls"] <= SAFE_FALLS for c in family)
    each = all(
        cells[c]["median_speed_mps"] >= CONDITION_RATIO * reference[c]["median_speed_mps"]
        for c in family
    )
    return {"speed": speed, "falls": falls, "speed in each": each, "all": speed and falls and each}


def goal_table(result: dict) -> str:
    """Per run: how many episodes meet the goal and each of its parts; then the
    episode-level U tests of :data:`PAIRS` (falls summed over the ladder, nominal speed)."""
    from gaitopt.report import stats

    runs = _episodes(result)
    reference = runs[HAND_TUNED][HAND_TUNED]
    lines = [
        f"| run | episodes | meet the goal | {NOMINAL_RATIO:g}x on the model | "
        f"<= {SAFE_FALLS} falls in each | {CONDITION_RATIO:g}x in each |",
        "|---" * 6 + "|",
    ]
    for run, episodes in runs.items():
        if run == HAND_TUNED:
            continue
        parts = [meets_goal(cells, reference) for cells in episodes.values()]
        n = len(parts)
        counts = [sum(p[k] for p in parts) for k in ("all", "speed", "falls", "speed in each")]
        lines.append(f"| {run} | {n} | " + " | ".join(f"{k}/{n}" for k in counts) + " |")
    lines.append("")
    lines.append(
        f"The goal's family: {', '.join(c for c in runs[HAND_TUNED][HAND_TUNED] if in_goal(c))}. "
        "Episode-level tests (exact U where nothing ties, two-sided), robust objective "
        "against the paper's:"
    )
    rows = []
    against = dict(PAIRS)
    for a in runs:
        match = re.fullmatch(r"(.+?)( @\d+)?", a)
        base, suffix = match.group(1), match.group(2) or ""
        b = against.get(base, "") + suffix
        if b not in runs:
            continue
        falls = {
            r: [sum(c["falls"] for c in cells.values()) for cells in runs[r].values()]
            for r in (a, b)
        }
        speed = {
            r: [100 * cells[NOMINAL]["median_speed_mps"] for cells in runs[r].values()]
            for r in (a, b)
        }
        tf = stats.mann_whitney_u(falls[a], falls[b], name_a=a, name_b=b, exact=True)
        ts = stats.mann_whitney_u(speed[a], speed[b], name_a=a, name_b=b, exact=True)
        rows.append(
            f"| {a} against {b} | {tf.median_a:g} against {tf.median_b:g} | "
            f"{tf.p_a_beats_b:.2f} | {stats.format_p(tf.p_value)} | "
            f"{ts.median_a:.1f} against {ts.median_b:.1f} | {ts.p_a_beats_b:.2f} | "
            f"{stats.format_p(ts.p_value)} |"
        )
    if not rows:
        return "\n".join([*lines, "none here (no run with the robust objective)."])
    lines.append("")
    lines.append(
        "| A against B | falls over the ladder, medians | P(A > B) | p "
        "| speed on the model (cm/s), medians | P(A > B) | p |"
    )
    lines.append("|---" * 7 + "|")
    return "\n".join(lines + rows)


def _replace(page: str, start: str, end: str, body: str) -> str:
    pattern = re.compile(re.escape(start) + r".*?" + re.escape(end), re.S)
    block = f"{start}\n{body}\n{end}"
    return pattern.sub(lambda _m: block, page)


def render(page: str) -> str:
    """``page`` with every generated block replaced from its data file."""
    for path in sorted(DATA.glob("*.json")):
        name = path.stem
        start, end = f"<!-- generated: {name} -->", f"<!-- end: {name} -->"
        goal_start, goal_end = f"<!-- goal: {name} -->", f"<!-- end goal: {name} -->"
        if start not in page and goal_start not in page:
            continue
        result = json.loads(path.read_text(encoding="utf-8"))
        if start in page:
            page = _replace(page, start, end, table(result))
        if goal_start in page:
            page = _replace(page, goal_start, goal_end, goal_table(result))
    return page


def trade_off(result: dict) -> dict[str, list[tuple[int, float]]]:
    """Per run (the hand-tuned gait under its own name): for each episode's gait, (falls
    summed over the ladder, speed on the model as a multiple of the hand-tuned gait's)."""
    runs = _episodes(result)
    reference = runs[HAND_TUNED][HAND_TUNED][NOMINAL]["median_speed_mps"]
    return {
        run: [
            (
                sum(c["falls"] for c in cells.values()),
                cells[NOMINAL]["median_speed_mps"] / reference,
            )
            for cells in episodes.values()
        ]
        for run, episodes in runs.items()
    }


def draw_group(results: dict[str, dict], path: Path) -> None:
    """One panel per stress result (title: its name): every episode's gait as a dot at
    (falls summed over the ladder, speed on the model over the hand-tuned gait's), a
    colour per run, the hand-tuned gait a star; the goal's 1.6x as a dashed line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gaitopt.outputs import atomic_write
    from gaitopt.report.stress_plot import COLOURS

    fig, axes = plt.subplots(
        1, len(results), figsize=(5.5 * len(results), 4.5), sharex=True, sharey=True
    )
    axes = [axes] if len(results) == 1 else list(axes)
    colours: dict[str, str] = {}
    for ax, (name, result) in zip(axes, results.items(), strict=True):
        points = trade_off(result)
        walks = len(result["conditions"]) * result["cells"][0]["walks"]
        for run, values in points.items():
            base = run.split(" @")[0]
            xs, ys = zip(*values, strict=True)
            if run == HAND_TUNED:
                ax.scatter(xs, ys, marker="*", s=160, color="black", zorder=3, label=run)
                continue
            colour = colours.setdefault(base, COLOURS[len(colours) % len(COLOURS)])
            ax.scatter(xs, ys, s=22, color=colour, alpha=0.8, label=base)
        ax.axhline(NOMINAL_RATIO, color="grey", linestyle="--", linewidth=1)
        ax.set_title(f"{name}: every episode's recommendation", fontsize=10)
        ax.set_xlabel(f"falls over the ladder (of {walks} walks)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("speed on the model / hand-tuned gait's")
    axes[0].legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    with atomic_write(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the page is stale")
    parser.add_argument("--figure", action="store_true", help=f"draw {FIGURE.name} too")
    args = parser.parse_args()
    if args.figure:
        results = {
            title: json.loads((DATA / f"{name}.json").read_text(encoding="utf-8"))
            for name, title in GROUP_READINGS.items()
            if (DATA / f"{name}.json").exists()
        }
        if results:
            draw_group(results, FIGURE)
    page = PAGE.read_text(encoding="utf-8")
    new = render(page)
    if args.check:
        if new != page:
            print(f"{PAGE} differs from {DATA}: run python docs/make_robustness.py")
            return 1
        return 0
    PAGE.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
