"""The paper's figures as PNG files, each drawn from stored or simulated trials.

- Fig. 2 / Fig. 3 / Sec. VIII-C's box plots are :mod:`gaitopt.report.box_figure`'s;
  here what they share with the other figures: episode colours and
  :func:`notch_fits` (a notch, median +- 1.57 IQR / sqrt n as
  ``gaitopt.experiments.protocol.summarize``, is drawn only where it lies inside the box).
- :func:`evolution_plot`: Fig. 5, the fitness of every trial of a run's episodes,
  falls marked, with the running best and the re-evaluated best, on a y range that
  can be shared by all runs of an experiment (:func:`fitness_limits`).
- :func:`phase_reset_plot`: Fig. 1, the trunk phase with and without the reset.

matplotlib is imported inside each function, through its object-oriented API only
(no pyplot, no global state), so drawing works without a display.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt.params import PARAMETERS
from gaitopt.report.data import (
    RunData,
    episode_best_individual,
    running_best,
)
from gaitopt.report.phase import PhaseResetTraces, largest_reset

DPI = 110
"""Dots per inch the figures are laid out at (text sizes are in points of that)."""
SAVE_DPI = 2 * DPI
"""Dots per inch they are saved at: sharp on a high-density screen shown at ``DPI``."""
_GREEK = {"ψ": r"\psi", "λ": r"\lambda", "ρ": r"\rho", "Φ": r"\Phi"}
_SYMBOLS = {p.symbol for p in PARAMETERS}
_SHORT = ("timeout", "stopped")
"""Ends short of d_exp without a fall: the simulator's time limit, a robot stopped."""


def mathtext(symbol: str) -> str:
    """A Table I symbol as matplotlib mathtext: ``λ_FootSwing`` -> ``$\\lambda_{...}$``."""
    head, sep, tail = symbol.partition("_")
    base = "".join(_GREEK.get(ch, ch) for ch in head)
    if sep:
        return f"${base}_{{\\mathrm{{{tail}}}}}$"
    return f"${base}$"


def axis_label(label: str) -> str:
    """A label with its parameter symbol in mathtext: ``P1 + λ_FootSwing`` -> ``P1 + $...$``."""
    head, _, last = label.rpartition(" ")
    if head in ("P1 +", "P1 −") and last in _SYMBOLS:
        return f"{head} {mathtext(last)}"
    return label


def _marker(sign: int) -> str:
    return "^" if sign < 0 else "v"  # LEFT = -1 (gaitopt.gait.engine)


def _leg_colour(sign: int) -> str:
    return "#d62728" if sign < 0 else "#1f77b4"


TITLE_CHARS_PER_INCH = 14
"""Characters of a 9 pt title that fit in an inch of figure width, with room to spare."""


def title_lines(text: str, width_in: float) -> str:
    """``text`` wrapped onto lines that fit a figure ``width_in`` inches wide (9 pt).

    A description longer than the figure is wide would otherwise be cut at both
    edges of the saved picture.
    """
    return "\n".join(textwrap.wrap(text, max(20, int(TITLE_CHARS_PER_INCH * width_in))))


def _figure(width_in: float, height_in: float) -> Any:
    from matplotlib.figure import Figure

    return Figure(figsize=(width_in, height_in), dpi=DPI, layout="constrained")


def _save(fig: Any, path: Path | str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=SAVE_DPI)
    return path


def notch_fits(values: Any) -> bool:
    """Whether the notch (median +- 1.57 IQR / sqrt n) lies inside the box (q1 to q3).

    Where it does not (a handful of values), it folds out past the quartiles into
    horns and says nothing a box does not; such boxes are drawn without a notch.
    """
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return False
    q1, median, q3 = np.percentile(v, [25, 50, 75])
    half = 1.57 * (q3 - q1) / math.sqrt(v.size)
    return bool(q3 > q1 and median - half >= q1 and median + half <= q3)


EPISODE_COLOURS = (
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
    "#393b79", "#8c6d31", "#637939", "#843c39", "#7b4173", "#000000",
)  # fmt: skip
"""One colour per episode (stored index modulo 16), in the box plot's dots and Fig. 5's
lines: matplotlib's tab10, then six darker ones, so that 10 episodes (the paper's E)
and up to 16 never share a colour."""


def episode_colour(episode: int) -> str:
    """The colour of a stored episode index, the same in every figure."""
    return EPISODE_COLOURS[episode % len(EPISODE_COLOURS)]


def fitness_limits(runs: Sequence[RunData]) -> tuple[float, float]:
    """One y range for Fig. 5 of every run in ``runs``: all search trials and
    re-evaluations, clipped to 3 IQR beyond the quartiles (the rest are outliers,
    drawn at the edge), with a margin."""
    values = np.array(
        [p.fitness for r in runs for pts in r.search.values() for p in pts]
        + [v for r in runs for v in r.reeval_fitness],
        dtype=float,
    )
    values = values[np.isfinite(values)]
    if not values.size:
        return 0.0, 1.0
    q1, q3 = np.percentile(values, [25, 75])
    iqr = q3 - q1
    lo = max(float(values.min()), q1 - 3.0 * iqr)
    hi = min(float(values.max()), q3 + 3.0 * iqr)
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    margin = 0.04 * (hi - lo)
    return lo - margin, hi + margin


def running_best_falls(run: RunData) -> bool:
    """Whether the running best of any episode of ``run`` ever falls."""
    return any(bool(np.any(np.diff(running_best(pts)) < 0)) for pts in run.search.values())


def running_best_label(run: RunData) -> str:
    """What Fig. 5's line is, for its legend: the best mean so far, which falls where the
    leader, tried again, scores less (said only where it does)."""
    falls = (
        "; it falls where the leader, tried again, scores less" if running_best_falls(run) else ""
    )
    return f"best mean so far (a gait's mean over its trials{falls})"


def evolution_plot(
    run: RunData,
    path: Path | str,
    *,
    first_trial: int = 1,
    limits: tuple[float, float] | None = None,
) -> Path:
    """Fig. 5 for one run: every search trial's fitness over its episode.

    Trials that reached d_exp are dots, falls crosses, trials that ended short of
    d_exp without a fall (time limit; a robot stopped) open squares; the line is the
    running best (best mean of any vector so far); the diamond with its bar at the
    end is the re-evaluated mean (min to max) of the episode's best individual. The
    legend lists only the kinds of point that occur, and names the line
    (:func:`running_best_label`): one episode's line is labelled so, several episodes'
    lines by their episode, with one grey entry for what they are.

    Args:
        first_trial: the number the axis gives the first trial (stored indices count
            from 0; what a person reads, from 1).
        limits: the y range (e.g. :func:`fitness_limits` of all runs of an
            experiment); values outside it are drawn at its edge as open triangles.
            None: the run's own range.
    """
    from matplotlib.ticker import MaxNLocator

    from gaitopt.report.labels import shown_number

    fig = _figure(7.0, 3.8)
    ax = fig.add_subplot()
    episodes = sorted(run.search)
    lo, hi = limits if limits is not None else (-math.inf, math.inf)
    occurs = {"walked": False, "fell": False, "late": False, "clipped": False}
    line_label = running_best_label(run)
    for episode in episodes:
        colour = episode_colour(episode)
        points = run.search[episode]
        idx = np.array([p.trial_index + first_trial for p in points])
        fit = np.array([p.fitness for p in points])
        fell = np.array([p.fell for p in points])
        late = np.array([p.reason in _SHORT for p in points])
        walked = ~fell & ~late
        shown = np.clip(fit, lo, hi)
        inside = fit == shown
        for key, mask, style in (
            ("walked", walked, {"marker": "o", "markersize": 2.5, "alpha": 0.6}),
            ("fell", fell, {"marker": "x", "markersize": 4, "alpha": 0.8}),
            ("late", late, {"marker": "s", "mfc": "none", "markersize": 4, "alpha": 0.8}),
        ):
            keep = mask & inside
            occurs[key] |= bool(np.any(mask))
            ax.plot(idx[keep], fit[keep], linestyle="none", color=colour, **style)
        for edge, marker in ((lo, "v"), (hi, "^")):
            out = ~inside & (shown == edge)
            if np.any(out):
                occurs["clipped"] = True
                ax.plot(idx[out], shown[out], marker, mfc="none", color=colour, markersize=5)
        ax.step(
            idx,
            np.clip(running_best(points), lo, hi),
            where="post",
            color=colour,
            linewidth=1.4,
            label=line_label if len(episodes) == 1 else f"episode {shown_number(episode)}",
        )
        best = episode_best_individual(run, episode)
        if best is not None:
            _, values = best
            mean = float(np.clip(np.mean(values), lo, hi))
            x_end = idx.max() + 0.02 * max(1, idx.max())
            ax.errorbar(
                [x_end],
                [mean],
                yerr=[
                    [max(0.0, mean - max(min(values), lo))],
                    [max(0.0, min(max(values), hi) - mean)],
                ],
                fmt="D",
                color=colour,
                markersize=5,
                capsize=3,
                markeredgecolor="black",
            )
    entries = [
        ("walked", {"marker": "o", "markersize": 3}, "reached d_exp"),
        ("fell", {"marker": "x", "markersize": 4}, "fell"),
        ("late", {"marker": "s", "mfc": "none", "markersize": 4}, "short of d_exp, no fall"),
        ("clipped", {"marker": "v", "mfc": "none", "markersize": 5}, "outside the axis (clipped)"),
    ]
    for key, style, label in entries:
        if occurs[key]:
            ax.plot([], [], linestyle="none", color="grey", label=label, **style)
    if len(episodes) > 1:
        ax.plot([], [], color="grey", linewidth=1.4, label=f"lines: {line_label}")
    if run.reevals:
        ax.plot([], [], "D", color="grey", markeredgecolor="black", label="best, re-evaluated")
    if limits is not None:
        ax.set_ylim(*limits)
    ax.set_xlabel(f"trial of the episode (from {first_trial})")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("fitness f(d, v)")
    ax.grid(alpha=0.3)
    n_entries = len(episodes) + (len(episodes) > 1) + sum(occurs.values()) + bool(run.reevals)
    fig.legend(fontsize=7, loc="outside lower center", ncols=min(n_entries, 6))
    ax.set_title(f"{axis_label(run.label)}: fitness during the search", fontsize=9)
    return _save(fig, path)


def phase_reset_plot(traces: PhaseResetTraces, path: Path | str, *, window_s: float = 3.0) -> Path:
    """Fig. 1 from two real trials: the trunk phase with the reset and without.

    Top: the trunk phase over ``window_s`` after the first contact, contacts marked
    (triangles: left foot up, right foot down). Middle: the phase's offset from the
    free-running clock, which each reset moves by Delta over T_Trans. Bottom: the
    largest reset of the window close up as Fig. 1 draws it: phi_Old, phi_Target =
    phi_Old + Delta and phi_Trunk fading linearly from one to the other.
    """
    on, off = traces.with_reset, traces.without_reset
    fig = _figure(7.5, 8.4)
    top, middle, bottom = fig.subplots(3, 1)
    lo, hi = phase_window(traces, window_s)
    for trace, style, name in ((on, "-", "with phase reset"), (off, "--", "without")):
        keep = (trace.time_s >= lo) & (trace.time_s <= hi)
        wrapped = trace.phase_rad[keep].copy()
        jumps = np.flatnonzero(np.abs(np.diff(wrapped)) > math.pi) + 1
        shown = np.insert(wrapped, jumps, np.nan)  # no vertical lines at the wrap
        times = np.insert(trace.time_s[keep], jumps, np.nan)
        top.plot(times, shown / math.pi, style, linewidth=1.2, label=name)
        middle.plot(
            trace.time_s[keep], trace.offset_rad[keep] / math.pi, style, linewidth=1.2, label=name
        )
    for t, sign, _ in on.contacts:
        if lo <= t <= hi:
            for ax in (top, middle):
                ax.axvline(t, color="#888888", linewidth=0.6, alpha=0.6)
            top.plot([t], [1.12], _marker(sign), color=_leg_colour(sign), markersize=5)
    for t, sign, _ in off.contacts:
        if lo <= t <= hi:
            top.plot([t], [-1.12], _marker(sign), color="#999999", markersize=4)
    top.set_ylabel(r"$\phi_\mathrm{Trunk}\,/\,\pi$")
    top.set_ylim(-1.2, 1.2)
    top.set_title(
        f"trunk phase, seed {traces.seed}: foot contacts with the reset at the top "
        "(▲ left, ▼ right), without it at the bottom",
        fontsize=8,
    )
    middle.set_ylabel(r"$(\phi_\mathrm{Trunk} - 2\pi\psi t)\,/\,\pi$")
    middle.set_xlabel("time (s)")
    # the line styles of both panels, where the offset (which starts at 0) leaves room
    # and no contact marker is hidden
    middle.legend(fontsize=7, loc="upper left", framealpha=0.9)
    middle.set_title(
        "offset from the free-running clock: each reset adds Δ over T_Trans", fontsize=8
    )
    for ax in (top, middle):
        ax.set_xlim(lo, hi)
        ax.grid(alpha=0.3)
    _zoom(bottom, traces, lo, hi)
    return _save(fig, path)


def phase_window(traces: PhaseResetTraces, window_s: float = 3.0) -> tuple[float, float]:
    """The time span (s) the top two panels of Fig. 1 show: from 0.3 s before the
    first contact to ``window_s`` after it, cut where the traces end."""
    on = traces.with_reset
    first = on.contacts[0][0] if on.contacts else (on.time_s[0] if on.time_s.size else 0.0)
    ends = [t.time_s[-1] for t in (on, traces.without_reset) if t.time_s.size]
    end = max(ends) if ends else first + window_s
    return max(0.0, first - 0.3), min(first + window_s, end)


def _zoom(ax: Any, traces: PhaseResetTraces, start_s: float, end_s: float) -> None:
    on = traces.with_reset
    reset = largest_reset(on, start_s, end_s)
    if reset is None:
        ax.text(0.5, 0.5, "no phase reset in this trial", ha="center", transform=ax.transAxes)
        ax.set_axis_off()
        return
    t_fc, _, delta = reset
    t_trans = traces.t_trans_s
    lo, hi = t_fc - 0.08, t_fc + t_trans + 0.08
    keep = (on.time_s >= lo) & (on.time_s <= hi)
    t = on.time_s[keep]
    phase = np.unwrap(on.phase_rad[keep])
    before = t <= t_fc
    if not np.any(before):
        ax.set_axis_off()
        return
    anchor_t, anchor_phase = t[before][-1], phase[before][-1]
    old = anchor_phase + 2.0 * math.pi * traces.psi_hz * (t - anchor_t)
    ax.plot(t, old / math.pi, "--", color="#555555", label=r"$\phi_\mathrm{Old}$ (no reset)")
    ax.plot(
        t[t >= anchor_t],
        (old[t >= anchor_t] + delta) / math.pi,
        ":",
        color="#2ca02c",
        linewidth=1.6,
        label=r"$\phi_\mathrm{Target} = \phi_\mathrm{Old} + \Delta_\mathrm{Reset}$",
    )
    ax.plot(t, phase / math.pi, "-", color="#1f77b4", linewidth=1.6, label=r"$\phi_\mathrm{Trunk}$")
    ax.axvline(t_fc, color="#d62728", linewidth=0.8)
    ax.axvline(t_fc + t_trans, color="#d62728", linewidth=0.8, linestyle="--")
    label = {"fontsize": 9, "bbox": {"facecolor": "white", "edgecolor": "none", "alpha": 0.8}}
    bottom_y = ax.get_ylim()[0]
    ax.text(t_fc, bottom_y, r" $t_\mathrm{FootContact}$", va="bottom", **label)
    ax.text(
        t_fc + t_trans,
        bottom_y,
        r"$t_\mathrm{FootContact} + T_\mathrm{Trans}$ ",
        va="bottom",
        ha="right",
        **label,
    )
    ax.set_xlim(lo, hi)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(r"unwrapped phase / $\pi$")
    ax.set_title(
        f"the largest reset above, close up (as Fig. 1): Δ = {delta / math.pi:+.3f}π, "
        f"T_Trans = {t_trans:.3f} s",
        fontsize=8,
    )
    ax.legend(fontsize=8, loc="upper left", framealpha=0.9)
    ax.grid(alpha=0.3)
