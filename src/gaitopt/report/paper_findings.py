"""The paper's findings (Sec. VIII), as data: each statement, the figure's group of runs
it is about, and the configurations it compares (:mod:`gaitopt.report.findings` tests
them on stored runs)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

BEST_TOLERANCE = 0.05
"""How far a best individual's re-evaluated mean may lie from a value the paper quotes
("about 1.6") and still count as that value: the paper's own two PSO figures, 1.61 and
1.60, differ by a fifth of it."""

Claim = Literal["ahead", "not-behind", "no-difference", "best-about"]


@dataclass(frozen=True)
class Finding:
    """One statement of the paper, as a test on one figure's group of runs.

    Attributes:
        key: short name, unique on the page (``B1``).
        section: where the paper says it (``VIII-B``).
        group: the experiment group whose runs it compares (``fig3``).
        statement: the paper's claim, in words.
        claim: ``ahead``: ``a`` outperforms ``b``; ``not-behind``: ``a`` is not
            worse than ``b`` ("nearly as good"); ``no-difference``: ``a`` and ``b``
            perform alike; ``best-about``: ``a``'s best individual has a
            re-evaluated mean of about ``value``.
        a, b: configuration names (``b`` empty for ``best-about``).
        value: the paper's figure for ``best-about``.
        short: the claim in a few words, for a one-line table row (:attr:`label`).
    """

    key: str
    section: str
    group: str
    statement: str
    claim: Claim
    a: str
    b: str = ""
    value: float = math.nan
    short: str = ""

    @property
    def label(self) -> str:
        """:attr:`short`, or the whole :attr:`statement` where there is none."""
        return self.short or self.statement

    @property
    def is_comparison(self) -> bool:
        return self.claim != "best-about"


PAPER_FINDINGS: tuple[Finding, ...] = (
    *(
        Finding(
            f"A{i}",
            "VIII-A",
            "fig2",
            f"{label} performs better than random search",
            "ahead",
            name,
            "random",
            short=f"{label} ahead of random search",
        )
        for i, (name, label) in enumerate(
            (
                ("pgrl", "PGRL"),
                ("pgrl1", "PGRL 1"),
                ("pgrl2", "PGRL 2"),
                ("pso1", "PSO 1"),
                ("pso2", "PSO 2"),
            ),
            start=1,
        )
    ),
    Finding(
        "A6",
        "VIII-A",
        "fig2",
        "PGRL 2 outperforms PGRL 1",
        "ahead",
        "pgrl2",
        "pgrl1",
        short="PGRL 2 ahead of PGRL 1",
    ),
    Finding(
        "A7",
        "VIII-A",
        "fig2",
        "PSO 2 performs better than PSO 1",
        "ahead",
        "pso2",
        "pso1",
        short="PSO 2 ahead of PSO 1",
    ),
    Finding(
        "A8",
        "VIII-A",
        "fig2",
        "PGRL 2 performs nearly as well as the best PSO configuration (PSO 2)",
        "not-behind",
        "pgrl2",
        "pso2",
        short="PGRL 2 nearly as good as PSO 2",
    ),
    Finding(
        "A9",
        "VIII-A",
        "fig2",
        "PSO 1 finds a best individual of 1.61",
        "best-about",
        "pso1",
        value=1.61,
        short="PSO 1's best about 1.61",
    ),
    Finding(
        "A10",
        "VIII-A",
        "fig2",
        "PSO 2 finds a best individual of 1.6",
        "best-about",
        "pso2",
        value=1.60,
        short="PSO 2's best about 1.6",
    ),
    *(
        Finding(
            f"B{i}",
            "VIII-B",
            "fig3",
            f"phase resetting outperforms no phase resetting ({label})",
            "ahead",
            f"{stem}-pr",
            f"{stem}-nopr",
            short=f"phase resetting helps ({brief})",
        )
        for i, (stem, label, brief) in enumerate(
            (
                ("pgrl", "plain PGRL", "plain PGRL"),
                ("pgrl-ss", "with SS", "with SS"),
                ("pgrl-ss-as", "with SS and AS", "SS + AS"),
            ),
            start=1,
        )
    ),
    Finding(
        "B4",
        "VIII-B",
        "fig3",
        "sequential sampling helps (with PR)",
        "ahead",
        "pgrl-ss-pr",
        "pgrl-pr",
        short="sequential sampling helps (with PR)",
    ),
    Finding(
        "B5",
        "VIII-B",
        "fig3",
        "sequential sampling helps (without PR)",
        "ahead",
        "pgrl-ss-nopr",
        "pgrl-nopr",
        short="sequential sampling helps (no PR)",
    ),
    Finding(
        "B6",
        "VIII-B",
        "fig3",
        "an adaptive step size helps on top of SS (with PR)",
        "ahead",
        "pgrl-ss-as-pr",
        "pgrl-ss-pr",
        short="adaptive step helps SS (with PR)",
    ),
    Finding(
        "B7",
        "VIII-B",
        "fig3",
        "an adaptive step size helps on top of SS (without PR)",
        "ahead",
        "pgrl-ss-as-nopr",
        "pgrl-ss-nopr",
        short="adaptive step helps SS (no PR)",
    ),
    Finding(
        "C1",
        "VIII-C",
        "params",
        "a_FootPitch should be included (P1 + a_FootPitch ahead of P1)",
        "ahead",
        "P1+a_footpitch",
        "P1",
        short="adding a_FootPitch helps",
    ),
    Finding(
        "C2",
        "VIII-C",
        "params",
        "lambda_FootSwing should be included (P1 + lambda_FootSwing ahead of P1)",
        "ahead",
        "P1+lambda_footswing",
        "P1",
        short="adding lambda_FootSwing helps",
    ),
    Finding(
        "C3",
        "VIII-C",
        "params",
        "T_Trans is not relevant (P1 - T_Trans performs like P1)",
        "no-difference",
        "P1-t_trans",
        "P1",
        short="T_Trans not relevant",
    ),
)
"""Every finding of Sec. VIII the page gives a verdict on, in the paper's order."""
