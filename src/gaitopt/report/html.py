"""``gaitopt report``: one self-contained HTML page per experiment, plus its PNGs.

For every experiment in the store (the runs of one configuration file) the page
holds, in this order: the answer (which configuration leads, by how much, and how
sure the test with the episode as its unit is, :mod:`~gaitopt.report.page_answer`);
the runs with their progress and how long they took; the
notched box plot with its summary table and the pairwise U tests; the best gait
(its video, a filmstrip of it, Table II and Fig. 1 drawn from it); Fig. 5 for every
run; the configurations as stored. Images and the video are embedded as data
URIs, so the page is one file to mail or archive; the same PNGs and the MP4 also
lie in ``OUT/<experiment>/``.

Everything is drawn anew on every call, so re-running after more trials updates
the pages; only the video is reused when its gait, seed and settings are the same
(it is named by their hash).

This module writes the pages; their parts are :mod:`~gaitopt.report.page_results`
(runs, box plots, tests, configurations), :mod:`~gaitopt.report.page_best` (the best
gait) and :mod:`~gaitopt.report.html_parts` (settings and building blocks).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from gaitopt.experiments.store import Store
from gaitopt.report import data as rdata
from gaitopt.report import html_parts as h
from gaitopt.report import page_best as best
from gaitopt.report import page_results as results
from gaitopt.report.html_parts import Progress, ReportSettings
from gaitopt.report.page_answer import answer, answer_html

__all__ = ["Page", "Progress", "ReportSettings", "write_page", "write_report"]


DEFAULT_SETTINGS = ReportSettings()
"""What ``gaitopt report`` makes unless told otherwise."""


@dataclass(frozen=True)
class Page:
    """One written page: its experiment and the files made for it."""

    experiment: str
    path: Path
    images: tuple[Path, ...]
    video: Path | None


def write_page(
    experiment: rdata.Experiment,
    store: Store,
    out_dir: Path,
    *,
    settings: ReportSettings = DEFAULT_SETTINGS,
    progress: Progress = lambda _message: None,
) -> Page:
    """Draw everything of one experiment and write ``OUT/<name>.html``."""
    from gaitopt.report import box_figure, figures

    slug = h.slug(experiment.name)
    folder = out_dir / slug
    folder.mkdir(parents=True, exist_ok=True)
    images: list[Path] = []
    box_path = folder / "boxplot.png"
    if any(r.reeval_fitness for r in experiment.runs):
        progress(f"{experiment.name}: box plots")
        box = box_figure.box_plot(experiment, box_path)
        images.append(box)
        box_html = h.img(
            box, "box plots of the re-evaluated fitness", settings.embed, out_dir, scale=0.5
        )
    else:  # a running experiment before its first episode ends: nothing to draw yet
        box_path.unlink(missing_ok=True)  # an earlier report's plot would show stale data
        box_html = f'<p class="note">{results.NO_REEVALS_YET}</p>'
    body = [
        f"<h1>{h.esc(experiment.name)}</h1>",
        f"<p>{h.esc(experiment.description)}</p>" if experiment.description else "",
        answer_html(answer(experiment)),
        f'<p class="note">Database <code>{h.esc(store.path)}</code>; written '
        f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())} by "
        f"<code>gaitopt report</code>; {len(experiment.runs)} runs, {_when(experiment.runs)}. "
        "Run it again after more trials to update this page.</p>",
        results.runs_section(experiment),
        results.box_section(experiment, box_html),
        results.recommended_section(experiment, store),
    ]
    best_html, video = best.best_section(
        experiment, store, folder, out_dir, settings, images, progress
    )
    body.append(best_html)
    body.append("<h2>Fitness during the search (Fig. 5)</h2>")
    searched = [r for r in experiment.runs if r.search]
    limits = figures.fitness_limits(searched)
    body.append(f'<p class="note">{results.fig5_note(searched, limits)}</p>')
    for r in searched:
        progress(f"{experiment.name}: Fig. 5 of {r.name}")
        evo = figures.evolution_plot(r, folder / f"fig5-{h.slug(r.name)}.png", limits=limits)
        images.append(evo)
        body.append(
            h.img(evo, f"fitness during the search of {r.name}", settings.embed, out_dir, scale=0.5)
        )
    body.append(results.configs_section(experiment))
    page = out_dir / f"{slug}.html"
    page.write_text(
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>gaitopt report: {h.esc(experiment.name)}</title><style>{h.CSS}</style></head>"
        f"<body>{''.join(body)}</body></html>\n",
        encoding="utf-8",
    )
    return Page(experiment.name, page, tuple(images), video)


def write_report(
    store: Store,
    out_dir: Path | str,
    *,
    settings: ReportSettings = DEFAULT_SETTINGS,
    progress: Progress = lambda _message: None,
) -> list[Page]:
    """One page per experiment in ``store``, and ``index.html`` linking them."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    experiments = rdata.load_experiments(store)
    pages = [write_page(e, store, out, settings=settings, progress=progress) for e in experiments]
    (out / "index.html").write_text(_index_html(store, experiments, pages), encoding="utf-8")
    return pages


def _when(runs: tuple[rdata.RunData, ...]) -> str:
    """From the first trial to the last of some runs, UTC; "no trials yet" without any."""
    first = min((r.first_utc for r in runs if r.first_utc), default=None)
    last = max((r.last_utc for r in runs if r.last_utc), default=None)
    if first is None or last is None:
        return "no trials yet"
    first, last = first.replace("T", " ").rstrip("Z"), last.replace("T", " ").rstrip("Z")
    return f"trials from {first} to {last} UTC"


INDEX_NOTE = (
    "Median: of all the configuration's re-evaluated fitness values (E·K·R of them). "
    "Best: the highest mean fitness of any one re-evaluated individual (of its E·K), "
    "over that individual's R re-evaluations (on the simulated robot, the highest of "
    "the page's runs is its filmed best gait). It is the largest of E·K noisy means, "
    "so it is above what the method typically gives, and the more episodes the higher; "
    "compare configurations on their page, which opens with the comparison by episodes."
)
"""The index page's note under its tables: what "median" and "best" are."""


def _index_html(store: Store, experiments: list[rdata.Experiment], pages: list[Page]) -> str:
    """The index: every experiment with its title, when it ran, and its runs."""
    parts = [
        "<h1>gaitopt report</h1>",
        f'<p class="note">Database <code>{h.esc(store.path)}</code>; written '
        f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}.</p>",
    ]
    if not pages:
        parts.append("<p>No experiments stored yet.</p>")
    for e, page in zip(experiments, pages, strict=True):
        done = sum(results.episodes_done(r)[0] for r in e.runs)
        planned = sum(results.episodes_done(r)[1] for r in e.runs)
        rows = [
            [
                h.esc(r.label),
                f"<code>{h.esc(r.name)}</code>",
                results.episodes_text(r),
                str(r.n_search),
                str(len(r.reevals)),
                h.num(r.result.summary.median if r.result.summary else None),
                h.num(r.result.best_mean),
            ]
            for r in e.runs
        ]
        parts.append(
            f'<h2><a href="{h.esc(page.path.name)}">{h.esc(e.name)}</a></h2>'
            + (f"<p>{h.esc(e.description)}</p>" if e.description else "")
            + f'<p class="note">{len(e.runs)} run{"s" if len(e.runs) != 1 else ""}, '
            f"{done}/{planned} episodes done, {_when(e.runs)}; from "
            f"<code>{h.esc(e.source)}</code>.</p>"
            + h.table(
                [
                    "configuration",
                    "run",
                    "episodes",
                    "search trials",
                    "re-evaluations",
                    "median",
                    "best",
                ],
                rows,
                left=2,
            )
        )
    if pages:
        parts.append(f'<p class="note">{INDEX_NOTE}</p>')
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>gaitopt report</title><style>{h.CSS}</style></head><body>"
        f"{''.join(parts)}</body></html>\n"
    )
