"""The study at a glance: one line per finding, its shift with an interval, its verdict."""

from __future__ import annotations

import math

import numpy as np

from gaitopt.report import equivalence, findings, glance, stats
from gaitopt.report.paper_findings import PAPER_FINDINGS


def _side(name, medians=(), best=None):
    return findings.Side(name, name, 10, 10, None, best, tuple(medians))


def _compared(key, a, b, verdict="not reproduced"):
    f = next(f for f in PAPER_FINDINGS if f.key == key)
    test = stats.with_holm(stats.mann_whitney_u(a, b, exact=True), 0.5)
    return findings.Result(f, _side(f.a, a), _side(f.b, b), test, None, None, verdict, "")


def test_a_comparison_shows_its_shift_with_the_exact_interval_and_the_holm_p():
    rng = np.random.default_rng(3)
    a, b = 1.40 + 0.02 * rng.standard_normal(10), 1.32 + 0.02 * rng.standard_normal(10)
    g = glance.glance(_compared("A1", a, b, "reproduced"))
    shift, low, high = equivalence.shift_interval(a, b, alpha=0.025)
    assert (g.kind, g.estimate, g.low, g.high, g.p_holm) == ("shift", shift, low, high, 0.5)
    assert low < shift < high and low > 0.0  # clearly apart: the interval excludes 0
    # the 95 % interval is wider than the 90 % one the equivalence test reads
    _, low90, high90 = equivalence.shift_interval(a, b)
    assert low < low90 and high > high90
    assert glance.ours(g) == f"{shift:+.2f} [{low:+.2f}, {high:+.2f}]"
    assert glance.ours(g, with_p=True) == f"{shift:+.2f} [{low:+.2f}, {high:+.2f}], p 0.5"


def test_a_best_individual_is_ours_minus_the_papers_figure_without_an_interval():
    f = next(f for f in PAPER_FINDINGS if f.key == "A9")
    r = findings.Result(f, _side("pso1", best=1.497), None, None, None, None, "not reproduced", "")
    g = glance.glance(r)
    assert g.kind == "best" and math.isclose(g.estimate, 1.497 - 1.61)
    assert math.isnan(g.low) and glance.ours(g) == "best 1.50 (paper 1.61)"


def test_a_finding_without_values_shows_nothing_yet():
    f = next(f for f in PAPER_FINDINGS if f.key == "B1")
    r = findings.Result(f, _side(f.a), _side(f.b), None, None, None, "no verdict yet", "")
    g = glance.glance(r)
    assert g.kind == "none" and glance.ours(g) == "–"


def test_the_table_is_one_short_line_per_finding(tmp_path):
    rng = np.random.default_rng(4)
    results = [
        _compared(f.key, 1.4 + 0.02 * rng.standard_normal(10), 1.4 + 0.02 * rng.standard_normal(10))
        for f in PAPER_FINDINGS
        if f.is_comparison
    ]
    rows = glance.rows(results)
    table = glance.markdown_table(rows).splitlines()
    assert len(table) == 2 + len(results)
    for line, r in zip(table[2:], results, strict=True):
        cells = line.split(" | ")
        assert len(cells) == 4 and cells[0] == f"| {r.finding.key}"
        assert cells[1] == r.finding.label and len(cells[1]) <= 35  # one line on a laptop
    png = glance.draw(rows, tmp_path / "glance.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
