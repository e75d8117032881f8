"""Write the generated tables of docs/robustness.md from the committed stress results.

    python docs/make_robustness.py           # the page's tables from docs/data/robust/*.json
    python docs/make_robustness.py --check   # exit 1 if the page differs from the data

Each ``docs/data/robust/NAME.json`` is what ``gaitopt stress --out`` wrote; its table
replaces the page's block between ``<!-- generated: NAME -->`` and ``<!-- end: NAME
-->``. Gaits named ``RUN eN`` (a run's episodes) are summarised per run: the range of
their falls over the episodes, how many episodes fell in at most 2 of 20 walks, and
the median of their speed as a multiple of the hand-tuned gait's in the same
condition. tests/report/test_robustness_page.py checks that the page is current.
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
HAND_TUNED = "hand-tuned"
SAFE_FALLS = 2
"""The goal's bound: at most 2 falls in 20 walks."""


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


def render(page: str) -> str:
    """``page`` with every generated block replaced from its data file."""
    for path in sorted(DATA.glob("*.json")):
        name = path.stem
        start, end = f"<!-- generated: {name} -->", f"<!-- end: {name} -->"
        if start not in page:
            continue
        body = table(json.loads(path.read_text(encoding="utf-8")))
        pattern = re.compile(re.escape(start) + r".*?" + re.escape(end), re.S)
        block = f"{start}\n{body}\n{end}"
        page = pattern.sub(lambda _m, block=block: block, page)
    return page


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the page is stale")
    args = parser.parse_args()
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
