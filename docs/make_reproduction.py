"""Write the generated parts of docs/reproduction.md from the committed study data.

    python docs/make_reproduction.py           # the page's tables, its picture and box plots
    python docs/make_reproduction.py --check   # exit 1 if the page differs from the data
    python docs/make_reproduction.py --db ../runs/study.sqlite     # from a live store

What it runs, as a user would, on a fresh store that imports every archive in
docs/data/study/ (or on ``--db``): ``gaitopt status`` and ``gaitopt findings``, whose
outputs replace the page's blocks between ``<!-- generated: NAME -->`` and
``<!-- end: NAME -->``; the block ``glance`` (the short verdict table under the page's
first picture) is :func:`gaitopt.report.glance.markdown_table` of the same findings.
Unless ``--check``, it draws that picture (:func:`gaitopt.report.glance.draw`) into
docs/img/study/at-a-glance.png, and unless ``--no-images`` too it runs ``gaitopt
report --no-video`` into docs/img/study/, keeping its box plots, and draws the
tested statistic of every 200-trial run from the hand-tuned gait
(:mod:`gaitopt.report.episodes_figure`) into docs/img/study/recommended-200.png.
So every number on the page comes from the committed data by a command of the
repository; tests/report/test_reproduction_page.py checks that the page is current.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import re
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "reproduction.md"
DATA = ROOT / "docs" / "data" / "study"
IMAGES = ROOT / "docs" / "img" / "study"
GLANCE = IMAGES / "at-a-glance.png"


def gaitopt(*args: str) -> str:
    """``gaitopt ARGS`` in this process; its standard output. Raises on a non-zero exit."""
    from gaitopt.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(list(args))
    if code != 0:
        raise RuntimeError(f"gaitopt {' '.join(args)} exited {code}")
    return out.getvalue()


def restored_store(folder: Path) -> Path:
    """A store in ``folder`` holding every archive of docs/data/study/, in name order."""
    db = folder / "study.sqlite"
    for archive in sorted(DATA.glob("*.jsonl.xz")):
        gaitopt("import", str(archive), "--db", str(db))
    return db


def glances(db: Path) -> list[Any]:
    """:func:`gaitopt.report.glance.rows` of the paper's findings on the store ``db``
    (a :class:`gaitopt.report.glance.Glance` per finding, in the paper's order)."""
    from gaitopt.experiments.opening import open_store
    from gaitopt.report import data, findings, glance

    with open_store(db, read_only=True) as store:
        experiments = data.load_experiments(store)
    results = findings.evaluate(findings.PAPER_FINDINGS, findings.runs_by_group(experiments))
    return glance.rows(results)


def blocks(db: Path) -> dict[str, str]:
    """The page's generated blocks, by name, from the store ``db``."""
    from gaitopt.report import glance

    status = gaitopt("status", "--db", str(db)).splitlines()
    if status and status[0].endswith(":"):
        status = status[1:]  # the line naming the (temporary) database
    return {
        "glance": glance.markdown_table(glances(db)),
        "status": "```\n" + "\n".join(status) + "\n```",
        "findings": gaitopt("findings", "--db", str(db)).strip(),
    }


BLOCK = re.compile(
    r"(?P<head><!-- generated: (?P<name>[\w-]+) -->\n)(?P<body>.*?)"
    r"(?P<tail><!-- end: (?P=name) -->)",
    re.S,
)


def fill(page: str, generated: dict[str, str]) -> str:
    """``page`` with each generated block's body replaced; every name must be in it."""
    missing = set(generated) - {m.group("name") for m in BLOCK.finditer(page)}
    if missing:
        raise ValueError(f"{PAGE}: no block for {', '.join(sorted(missing))}")

    def body(m: re.Match[str]) -> str:
        text = generated.get(m.group("name"))
        return m.group(0) if text is None else m.group("head") + text + "\n" + m.group("tail")

    return BLOCK.sub(body, page)


BOX_PLOT = "boxplot.png"
"""The report's figure the page shows (its Fig. 5s and Fig. 1 stay in ``gaitopt report``)."""


COMPARED_WITH = {
    "tuning": (
        ("peers", "race-cma", "race-cma, σ0 = 0.05 (peers)"),
        ("confirm", "confirm-race-cma", "race-cma, σ0 = 0.05 (confirm)"),
    )
}
"""Groups whose question is a comparison with runs of other groups: (group,
configuration, label) of each run its box plot shows after the group's own."""


def images(db: Path, work: Path) -> None:
    """The report's box plot of every experiment in ``db``, into docs/img/study/GROUP/
    (the folder is emptied first; the at-a-glance picture is drawn again after); a
    group of :data:`COMPARED_WITH` is drawn with the runs it is compared with."""
    out = work / "report"
    gaitopt("report", "--db", str(db), "--out", str(out), "--no-video", "--link", "--quiet")
    if IMAGES.exists():
        shutil.rmtree(IMAGES)
    for png in sorted(out.glob(f"*/{BOX_PLOT}")):
        target = IMAGES / png.parent.name / png.name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(png, target)
    for group in COMPARED_WITH:
        comparison_plot(db, group)
    recommended_plot(db)


RECOMMENDED_200 = IMAGES / "recommended-200.png"
"""The tested statistic of every 200-trial run from the hand-tuned gait, one figure."""


def recommended_plot(db: Path) -> Path | None:
    """:func:`gaitopt.report.episodes_figure.draw` of the store ``db`` into
    :data:`RECOMMENDED_200`; None where the store holds none of its runs."""
    from gaitopt.experiments.opening import open_store
    from gaitopt.report import data, episodes_figure
    from gaitopt.report import team as teams

    with open_store(db, read_only=True) as store:
        experiments = data.load_experiments(store)
        groups = tuple(e.name for e in experiments)
        entries = teams.stored_entries(
            store, experiments, groups, early=(), kinds=(teams.RECOMMENDED,)
        )
    if not episodes_figure.layout(entries):
        return None
    return episodes_figure.draw(entries, RECOMMENDED_200)


def comparison_plot(db: Path, group: str) -> Path | None:
    """``group``'s box plot with the runs :data:`COMPARED_WITH` names beside its own, into
    docs/img/study/GROUP/boxplot.png; None where the store lacks the group."""
    import dataclasses

    from gaitopt.experiments.opening import open_store
    from gaitopt.report import box_figure, data

    with open_store(db, read_only=True) as store:
        experiments = {e.name: e for e in data.load_experiments(store)}
    if group not in experiments:
        return None
    own = experiments[group]
    others = [
        dataclasses.replace(run, label=label)
        for name, configuration, label in COMPARED_WITH[group]
        for run in experiments[name].runs
        if run.configuration == configuration
    ]
    compared = dataclasses.replace(own, runs=(*own.runs, *others))
    return box_figure.box_plot(compared, IMAGES / group / BOX_PLOT)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--db", type=Path, help="a store to read instead of the archives")
    parser.add_argument("--check", action="store_true", help="only compare; exit 1 if stale")
    parser.add_argument(
        "--no-images",
        action="store_true",
        help="leave the box plots in docs/img/study alone (the at-a-glance picture is drawn)",
    )
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        db = args.db or restored_store(Path(folder))
        page = PAGE.read_text()
        new = fill(page, blocks(db))
        if args.check:
            if new != page:
                print(f"{PAGE} is not what the data gives: run python docs/make_reproduction.py")
                return 1
            print(f"{PAGE} is current")
            return 0
        PAGE.write_text(new)
        print(f"wrote {PAGE}")
        if not args.no_images:
            images(db, Path(folder))
            print(f"wrote {IMAGES}")
        from gaitopt.report import glance

        print(f"wrote {glance.draw(glances(db), GLANCE)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
