"""RACE-CMA: gaitopt's own optimiser for a few hundred noisy trials from a good start.

A CMA-ES search distribution started at the hand-tuned vector, a fall-aware
estimate of every point worth recommending, and a final race that spends the end
of the budget on telling the best candidates apart (the paper's sequential
sampling moved to where it pays: the choice of the recommendation). The method,
with the reason for every choice, is in ``docs/optimizers.md``; in short:

Search (generation g, population lambda, one batch of lambda + 1 trials)::

    m   evaluated once, first (the incumbent's track record; trial 1 is x0)
    y_k = B D z_k,  z_k ~ N(0, I)             k = 1 .. lambda
    x_k = reflect(m + sigma y_k) into [0, 1]^N, one trial each
          (``walls = "clip"``: projected onto the box instead)
          (``mirrored``: in pairs y_k, -y_k, the better of each pair selectable)
    rank the x_k by their trial's expected fitness under a logistic fall model;
    CMA-ES update of m, sigma, C (Hansen 2016)
    restart (population x 2, from the recommendation) when sigma collapses
    (``wide_first_step``: sigma starts wider and narrows once, early, when the
    candidates fall clearly more often than the mean)

Final race (the last ``race_fraction`` of the budget; with ``race_full_budget``, less
of a shorter budget), successive halving over
``race_size`` candidates (the start x0, the average of the last half of the
means, the best estimated means), one batch of equal samples per round, the
worse half dropped after each round by the fall-aware estimate
(:mod:`gaitopt.optim.fall_model`).

Recommendation: the tracked vector (means, x0, the average) of highest estimate,
with its standard error and fall probability.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from gaitopt.optim import fall_model
from gaitopt.optim.base import (
    IDENTITY,
    OMIT_DEFAULT,
    BatchOptimizer,
    Recommendation,
    check_positive_int,
    check_unit_vector,
)

STEP_SIZE_RULES = ("csa", "tpa")
"""The step-size rules :class:`RaceCMASettings` knows (``step_size``)."""

WALL_RULES = ("reflect", "clip")
"""How a candidate beyond the box is brought into it (``walls``): mirrored at the wall,
or moved onto it."""


@dataclass(frozen=True)
class RaceCMASettings:
    """Attributes:
    sigma0: initial step size (units of the box): local around a good start.
    popsize: lambda; None = 4 + floor(3 ln N), CMA-ES's default.
    race_fraction: share of the budget spent on the final race, in [0, 1).
    race_size: candidates entering the race (>= 2).
    fall_below: trial values below it are falls (the paper's f < 1: d_exp not
        reached); None = no fall model, plain means.
    sigma_max: upper bound on sigma (units of the box).
    restart_sigma: restart when sigma * max(D) falls below it.
    fall_window_generations: generations of candidates the fall model is fitted to.
    first_step: None, or the expected length (units of the box) of the first
        generation's steps: sigma0 = first_step / sqrt(N) (replaces ``sigma0``), the
        same reach in every dimension.
    mean_rate: c_m, the share of CMA-ES's step the mean takes (1: CMA-ES's own);
        below 1 the candidates are drawn wider than the mean moves, so that their
        differences stand out of the noise while the mean averages over more
        generations.
    fall_model_radial: the fall model has, beside its linear term, a term in the
        squared distance from the mean (falls all around a mean that sits inside a
        stable region, not only in one direction).
    mirrored: the candidates come in mirrored pairs m + sigma y, m - sigma y (an odd
        lambda's last one alone), and only the better of a pair may be selected
        (pairwise selection; Brockhoff et al. 2010, Auger, Brockhoff and Hansen
        2011). The two of a pair lie equally far from the mean, so their comparison
        sees only the slope along their step: what they share (the curvature, the
        fall model's radial term) cancels, where independent candidates are ranked
        partly by how far each happened to go. Pairwise selection keeps the step
        size unbiased: two selected mirrors would cancel in the mean and shorten the
        evolution path.
    step_size: how sigma adapts: ``"csa"``, CMA-ES's cumulative step-size adaptation
        (the length of the evolution path), or ``"tpa"``, two-point adaptation
        (Hansen 2008; Hansen, Atamna and Auger 2014): from the second generation on,
        the first mirrored pair lies along the mean's last step, ahead and behind,
        and sigma grows while the point ahead ranks better than the point behind
        (the search travels in a line: longer steps pay) and shrinks while it ranks
        worse (the mean overshoots). It reads one comparison a generation, where CSA
        reads the sum of all the selected steps, which noise in the ranking
        shortens; under pure noise the comparison is a coin toss and sigma does not
        drift. Measured on race-cma3 it costs (docs/optimizers-measured.md, "What was
        tried after the sixth suite"): under noise the mean's first steps point
        mostly sideways, so the pair has no line to follow.
    fall_lookahead: where the fall model reads a candidate's fall probability at the
        start of the search, as a share l of the candidate's offset from the mean
        (m + l (x - m)); l rises to 1 by the race as the square of the share of the
        search done (:func:`fall_lookahead`). A candidate lies further out than the
        mean will step (the mean moves a fraction of the candidates' spread), so its
        own fall risk overstates the risk of the direction it points in: read at the
        candidate (1) the fall model holds the mean back while it travels, and a
        stumble anywhere makes every far candidate look risky. Late in the search, as
        the mean settles next to the edge, the reading moves out to the candidate
        itself, which keeps the mean off the edge. 1: read at the candidate
        throughout.
    wide_first_step: None, or the expected length (units of the box) of the steps the
        search begins with, wider than ``first_step`` (or ``sigma0``), to which the
        step narrows once (sigma scaled by their ratio) when in one of the first
        ``narrow_within_generations`` generations the candidates fall clearly more
        often than the mean: the share of the generation's candidates below
        ``fall_below`` exceeds the share of the mean's trials so far (this restart's)
        by at least ``narrow_at_fall_excess``. A start far from the best gaits gets the
        longer steps its differences need under noise; a start near the edge, where
        wide candidates fall and the mean does not, the short ones. Falls anywhere
        (stumbles, the start itself on the edge) fall the mean as often, and keep the
        wide step. Without a fall model (``fall_below`` None) the step never narrows.
    walls: how a candidate drawn beyond the box [0, 1]^N comes into it: ``"reflect"``,
        mirrored at the wall (:func:`reflect`), or ``"clip"``, moved onto the wall
        (each coordinate clipped). Mirrored candidates never lie on a wall, so where
        the best gaits lie on one (a parameter's range ends before the best value) the
        search's mean and the vectors it recommends stay a little inside; clipped ones
        reach it. The CMA-ES update takes its steps from the candidates as walked, so
        either way a wall shortens them.
    race_full_budget: None, or the budget (trials) from which the race takes its whole
        ``race_fraction``; below it the share shrinks in proportion, race_fraction *
        budget / race_full_budget (:func:`race_share`). A short budget leaves the search
        short of the best gaits, where a trial spent searching gains more than one spent
        telling the found gaits apart; a long one lets the search settle, where the
        choice is what is left to gain. None: ``race_fraction`` at every budget.

    The last eleven are left out of a run's identity at their defaults (runs stored
    before they existed keep theirs).
    """

    sigma0: float = 0.05
    popsize: int | None = None
    race_fraction: float = 0.2
    race_size: int = 5
    fall_below: float | None = 1.0
    sigma_max: float = 0.5
    restart_sigma: float = 1e-3
    fall_window_generations: int = 3
    first_step: float | None = field(default=None, metadata={IDENTITY: OMIT_DEFAULT})
    mean_rate: float = field(default=1.0, metadata={IDENTITY: OMIT_DEFAULT})
    fall_model_radial: bool = field(default=False, metadata={IDENTITY: OMIT_DEFAULT})
    mirrored: bool = field(default=False, metadata={IDENTITY: OMIT_DEFAULT})
    step_size: str = field(default="csa", metadata={IDENTITY: OMIT_DEFAULT})
    fall_lookahead: float = field(default=1.0, metadata={IDENTITY: OMIT_DEFAULT})
    wide_first_step: float | None = field(default=None, metadata={IDENTITY: OMIT_DEFAULT})
    narrow_within_generations: int = field(default=6, metadata={IDENTITY: OMIT_DEFAULT})
    narrow_at_fall_excess: float = field(default=0.25, metadata={IDENTITY: OMIT_DEFAULT})
    walls: str = field(default="reflect", metadata={IDENTITY: OMIT_DEFAULT})
    race_full_budget: int | None = field(default=None, metadata={IDENTITY: OMIT_DEFAULT})

    def __post_init__(self) -> None:
        for name in ("sigma0", "sigma_max", "restart_sigma"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
            if v <= 0:
                raise ValueError(f"{name} must be > 0, got {v}")
        if self.popsize is not None:
            check_positive_int(self.popsize, "popsize")
            if self.popsize < 2:
                raise ValueError(f"popsize must be >= 2, got {self.popsize}")
        f = self.race_fraction
        if isinstance(f, bool) or not isinstance(f, int | float) or not 0.0 <= f < 1.0:
            raise ValueError(f"race_fraction must be a number in [0, 1), got {f!r}")
        check_positive_int(self.race_size, "race_size")
        if self.race_full_budget is not None:
            check_positive_int(self.race_full_budget, "race_full_budget")
        check_positive_int(self.fall_window_generations, "fall_window_generations")
        if self.race_size < 2:
            raise ValueError(f"race_size must be >= 2, got {self.race_size}")
        fb = self.fall_below
        if fb is not None and (
            isinstance(fb, bool) or not isinstance(fb, int | float) or not math.isfinite(fb)
        ):
            raise ValueError(f"fall_below must be a finite number or None, got {fb!r}")
        for name in ("first_step", "wide_first_step"):
            v = getattr(self, name)
            if v is not None and (
                isinstance(v, bool)
                or not isinstance(v, int | float)
                or not math.isfinite(v)
                or v <= 0
            ):
                raise ValueError(f"{name} must be a finite number > 0 or None, got {v!r}")
        for name in ("mean_rate", "fall_lookahead", "narrow_at_fall_excess"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 < v <= 1.0:
                raise ValueError(f"{name} must be a number in (0, 1], got {v!r}")
        for name in ("fall_model_radial", "mirrored"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be true or false, got {getattr(self, name)!r}")
        check_positive_int(self.narrow_within_generations, "narrow_within_generations")
        if self.step_size not in STEP_SIZE_RULES:
            raise ValueError(
                f"step_size must be one of {', '.join(STEP_SIZE_RULES)}, got {self.step_size!r}"
            )
        if self.walls not in WALL_RULES:
            raise ValueError(f"walls must be one of {', '.join(WALL_RULES)}, got {self.walls!r}")

    def initial_sigma(self, n_dims: int) -> float:
        """The step size a restart begins with in ``n_dims`` dimensions (and the first
        start without ``wide_first_step``), the one a wide start narrows to."""
        if self.first_step is None:
            return self.sigma0
        return self.first_step / math.sqrt(n_dims)

    def wide_sigma(self, n_dims: int) -> float | None:
        """The step size the search begins with from ``wide_first_step``; None without."""
        if self.wide_first_step is None:
            return None
        return self.wide_first_step / math.sqrt(n_dims)


_RACE_CMA5 = RaceCMASettings(
    first_step=0.2,
    mean_rate=0.7,
    fall_model_radial=True,
    mirrored=True,
    fall_lookahead=0.5,
    wide_first_step=0.3,
)

PRESETS: dict[str, RaceCMASettings] = {
    "race-cma": RaceCMASettings(),
    "race-cma2": RaceCMASettings(first_step=0.2, mean_rate=0.7, fall_model_radial=True),
    "race-cma3": RaceCMASettings(
        first_step=0.2, mean_rate=0.7, fall_model_radial=True, mirrored=True
    ),
    "race-cma4": RaceCMASettings(
        first_step=0.2, mean_rate=0.7, fall_model_radial=True, mirrored=True, fall_lookahead=0.5
    ),
    "race-cma5": _RACE_CMA5,
    "race-cma6": replace(_RACE_CMA5, walls="clip"),
    "race-cma7": replace(_RACE_CMA5, walls="clip", race_full_budget=800),
    "race-cma-plain": RaceCMASettings(fall_below=None),
    "race-cma-norace": RaceCMASettings(race_fraction=0.0),
}
DEFAULT_PRESET = "race-cma"


# ------------------------------------------------------------------ the maths


@dataclass(frozen=True)
class CMAParams:
    """CMA-ES's default constants for N dimensions and population lambda (Hansen 2016)."""

    lam: int
    mu: int
    weights: np.ndarray  # shape (mu,), positive, sum 1
    mu_eff: float
    c_sigma: float
    d_sigma: float
    c_c: float
    c_1: float
    c_mu: float
    chi_n: float  # E|N(0, I)|


def cma_params(n: int, lam: int) -> CMAParams:
    """The standard strategy parameters for dimension ``n`` and population ``lam``."""
    mu = lam // 2
    w = math.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    w = w / w.sum()
    mu_eff = 1.0 / float(np.sum(w**2))
    c_sigma = (mu_eff + 2.0) / (n + mu_eff + 5.0)
    d_sigma = 1.0 + 2.0 * max(0.0, math.sqrt((mu_eff - 1.0) / (n + 1.0)) - 1.0) + c_sigma
    c_c = (4.0 + mu_eff / n) / (n + 4.0 + 2.0 * mu_eff / n)
    c_1 = 2.0 / ((n + 1.3) ** 2 + mu_eff)
    c_mu = min(1.0 - c_1, 2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((n + 2.0) ** 2 + mu_eff))
    chi_n = math.sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n))
    return CMAParams(lam, mu, w, mu_eff, c_sigma, d_sigma, c_c, c_1, c_mu, chi_n)


def mirrored_normals(rng: np.random.Generator, lam: int, n: int) -> np.ndarray:
    """``lam`` standard normal vectors (lam, n) in mirrored pairs: row k + lam // 2 is
    minus row k (k < lam // 2); an odd ``lam``'s last row is drawn alone."""
    half = lam // 2
    z = rng.standard_normal((half + lam % 2, n))
    return np.vstack([z[:half], -z[:half], z[half:]])


def pairwise_selectable(values: np.ndarray) -> np.ndarray:
    """``values`` (lam,) of candidates drawn by :func:`mirrored_normals`, with the worse
    of each mirrored pair set to -inf (never among the mu = lam // 2 selected); a tie
    keeps the first. An odd lambda's unpaired last candidate is kept."""
    half = values.size // 2
    out = np.asarray(values, dtype=float).copy()
    a, b = out[:half], out[half : 2 * half]
    first_better = a >= b
    out[:half] = np.where(first_better, a, -np.inf)
    out[half : 2 * half] = np.where(first_better, -np.inf, b)
    return out


def fall_lookahead(start: float, progress: float) -> float:
    """The share l of a candidate's offset from the mean at which the fall model reads
    its fall probability: ``start`` at ``progress`` 0 (the search's first trial), 1 at
    ``progress`` 1 (the race), l = start + (1 - start) progress^2 between; progress is
    clipped to [0, 1]."""
    t = min(1.0, max(0.0, progress))
    return start + (1.0 - start) * t * t


TPA_SMOOTHING = 0.3
"""c_s of two-point adaptation: the weight of the newest comparison in ``s``."""


def tpa_damping(n: int) -> float:
    """d_s of two-point adaptation in ``n`` dimensions: sigma changes by exp(s / d_s)
    a generation, at most e^(1 / sqrt(N)) (Hansen, Atamna and Auger 2014: sqrt(N))."""
    return math.sqrt(n)


def tpa_rank_difference(values: np.ndarray, ahead: int, behind: int) -> float:
    """How much better the point ``ahead`` (along the mean's last step) ranks than the
    point ``behind`` among ``values`` (lam,), higher better: (rank of behind - rank of
    ahead) / (lam - 1), in [-1, 1]; 1: ahead best and behind worst."""
    v = np.asarray(values, dtype=float)
    better_than_behind = int(np.sum(v > v[behind]))
    better_than_ahead = int(np.sum(v > v[ahead]))
    return (better_than_behind - better_than_ahead) / (v.size - 1)


def tpa_pair(z: np.ndarray, direction: np.ndarray, half: int) -> np.ndarray:
    """``z`` (lam, N) of :func:`mirrored_normals` with its first pair (rows 0 and
    ``half``) turned along ``direction`` (N,), ahead and behind, keeping row 0's length
    (the pair as long as a random one)."""
    out = z.copy()
    u = direction / np.linalg.norm(direction)
    out[0] = float(np.linalg.norm(z[0])) * u
    out[half] = -out[0]
    return out


def reflect(x: np.ndarray) -> np.ndarray:
    """Fold any real vector into [0, 1]^N by mirroring at the walls (period 2)."""
    t = np.mod(x, 2.0)
    return np.where(t > 1.0, 2.0 - t, t)


def into_box(x: np.ndarray, walls: str) -> np.ndarray:
    """``x`` (..., N) brought into [0, 1]^N by the rule ``walls`` (:data:`WALL_RULES`):
    :func:`reflect`, or each coordinate clipped onto the nearest wall."""
    if walls == "clip":
        return np.clip(x, 0.0, 1.0)
    return reflect(x)


@dataclass
class Distribution:
    """The CMA-ES state: mean m (N,), step sigma, covariance C (N, N), paths (N,)."""

    m: np.ndarray
    sigma: float
    C: np.ndarray
    p_sigma: np.ndarray
    p_c: np.ndarray
    generation: int = 0
    last_step: np.ndarray | None = None  # (N,): the mean's last move, box units
    tpa_s: float = 0.0  # two-point adaptation's smoothed rank difference

    @classmethod
    def start(cls, m: np.ndarray, sigma: float) -> Distribution:
        n = m.size
        return cls(m.copy(), float(sigma), np.eye(n), np.zeros(n), np.zeros(n))

    def factor(self) -> tuple[np.ndarray, np.ndarray]:
        """(B, D): C = B diag(D^2) B^T, B orthonormal (N, N), D (N,) > 0."""
        C = (self.C + self.C.T) / 2.0
        eigval, B = np.linalg.eigh(C)
        return B, np.sqrt(np.maximum(eigval, 1e-20))

    def sample(
        self,
        rng: np.random.Generator,
        lam: int,
        *,
        mirrored: bool = False,
        two_point: bool = False,
        walls: str = "reflect",
    ) -> np.ndarray:
        """lambda candidates, shape (lambda, N), brought into the box by ``walls``
        (:func:`into_box`); ``mirrored``: in
        the pairs of :func:`mirrored_normals`; ``two_point`` (after the mean's first step):
        rows 0 and lambda // 2 along that step, ahead and behind (:func:`tpa_pair`).

        x_k = m + sigma C^(1/2) z_k with the symmetric root C^(1/2) = B diag(D) B^T,
        not B D z_k: after the first generations C (a rank-mu update of I) has equal
        eigenvalues, whose eigenvectors B LAPACK may return in any basis, and which
        basis depends on the CPU's BLAS kernels (the study's race-cma runs, made on
        another machine, replayed here with other samples from trial 13 on). The
        root is the same matrix whatever the basis, so a run replays on any machine
        up to rounding; the distribution N(m, sigma^2 C) is the same.
        """
        B, D = self.factor()
        root = (B * D) @ B.T  # symmetric: C^(1/2)
        if mirrored:
            z = mirrored_normals(rng, lam, self.m.size)
        else:
            z = rng.standard_normal((lam, self.m.size))
        if two_point and self.has_two_point_pair(lam):
            z = tpa_pair(z, B @ ((B.T @ self.last_step) / D), lam // 2)  # C^(-1/2) step
        return into_box(self.m + self.sigma * z @ root, walls)

    def has_two_point_pair(self, lam: int) -> bool:
        """Whether a generation of ``lam`` has the two-point pair: after a first step
        of the mean (a step of length 0 gives no direction), ``lam`` >= 2."""
        return lam >= 2 and self.last_step is not None and bool(np.any(self.last_step != 0.0))

    def update(
        self,
        xs: np.ndarray,
        values: np.ndarray,
        p: CMAParams,
        sigma_max: float,
        mean_rate: float = 1.0,
        two_point_values: np.ndarray | None = None,
    ) -> None:
        """One CMA-ES generation from candidates ``xs`` (lambda, N) and their ``values``.

        Higher is better. The steps are taken from the reflected candidates, so a
        wall shortens them (the distribution learns where the box ends).
        ``two_point_values`` (lambda,): sigma adapts by two-point adaptation from
        these values of a generation sampled with ``two_point`` (its pair rows 0 and
        lambda // 2), not by CSA; it stays as it is in a generation without the pair.
        """
        had_pair = self.has_two_point_pair(p.lam)
        n = self.m.size
        order = np.argsort(-values, kind="stable")[: p.mu]
        y = (xs[order] - self.m) / self.sigma  # (mu, N)
        y_w = p.weights @ y
        B, D = self.factor()
        c_inv_sqrt_y = B @ ((B.T @ y_w) / D)
        step = mean_rate * self.sigma * y_w
        self.m = self.m + step
        self.p_sigma = (1.0 - p.c_sigma) * self.p_sigma + math.sqrt(
            p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff
        ) * c_inv_sqrt_y
        self.generation += 1
        norm_ps = float(np.linalg.norm(self.p_sigma))
        h_sigma = (
            norm_ps / math.sqrt(1.0 - (1.0 - p.c_sigma) ** (2 * self.generation))
            < (1.4 + 2.0 / (n + 1.0)) * p.chi_n
        )
        self.p_c = (1.0 - p.c_c) * self.p_c + h_sigma * math.sqrt(
            p.c_c * (2.0 - p.c_c) * p.mu_eff
        ) * y_w
        rank_mu = (y.T * p.weights) @ y
        delta = (1.0 - h_sigma) * p.c_c * (2.0 - p.c_c)
        self.C = (
            (1.0 - p.c_1 - p.c_mu + p.c_1 * delta) * self.C
            + p.c_1 * np.outer(self.p_c, self.p_c)
            + p.c_mu * rank_mu
        )
        if two_point_values is None:
            log_change = p.c_sigma / p.d_sigma * (norm_ps / p.chi_n - 1.0)
        elif had_pair:
            z = tpa_rank_difference(two_point_values, 0, p.lam // 2)
            self.tpa_s = (1.0 - TPA_SMOOTHING) * self.tpa_s + TPA_SMOOTHING * z
            log_change = self.tpa_s / tpa_damping(n)
        else:
            log_change = 0.0
        self.last_step = step
        self.sigma = min(sigma_max, self.sigma * math.exp(log_change))

    def spread(self) -> float:
        """sigma * max(D): the largest standard deviation of the search distribution."""
        return self.sigma * float(self.factor()[1].max())

    def to_json(self) -> dict[str, Any]:
        return {
            "m": self.m.tolist(),
            "sigma": self.sigma,
            "C": self.C.tolist(),
            "p_sigma": self.p_sigma.tolist(),
            "p_c": self.p_c.tolist(),
            "generation": self.generation,
            "last_step": None if self.last_step is None else self.last_step.tolist(),
            "tpa_s": self.tpa_s,
        }

    @classmethod
    def from_json(cls, s: dict[str, Any]) -> Distribution:
        return cls(
            np.asarray(s["m"], dtype=float),
            float(s["sigma"]),
            np.asarray(s["C"], dtype=float),
            np.asarray(s["p_sigma"], dtype=float),
            np.asarray(s["p_c"], dtype=float),
            int(s["generation"]),
            None if s.get("last_step") is None else np.asarray(s["last_step"], dtype=float),
            float(s.get("tpa_s", 0.0)),
        )


def race_share(race_fraction: float, budget: int, full_budget: int | None) -> float:
    """The share of a ``budget`` (trials) the final race takes: ``race_fraction``, scaled
    by budget / ``full_budget`` below ``full_budget`` (None: never scaled)."""
    if full_budget is None:
        return race_fraction
    return race_fraction * min(1.0, budget / full_budget)


def race_rounds(n_candidates: int) -> int:
    """Rounds of successive halving that bring ``n_candidates`` down to one."""
    return max(1, math.ceil(math.log2(n_candidates)))


# --------------------------------------------------------------- the optimiser


class RaceCMA(BatchOptimizer):
    """See the module docstring. Trials keyed ``["c", k]`` (candidate k of the
    generation) or ``["t", i]`` (tracked vector i: x0, means, race entries)."""

    kind = "race-cma"

    def __init__(
        self,
        n_dims: int,
        *,
        budget: int,
        seed: int,
        x0: np.ndarray | None = None,
        settings: RaceCMASettings | None = None,
    ) -> None:
        super().__init__(n_dims, seed=seed)
        self.settings = settings or RaceCMASettings()
        self.budget = check_positive_int(budget, "budget")
        x0 = check_unit_vector(x0, self.n_dims)
        self.x0 = x0 if x0 is not None else np.full(self.n_dims, 0.5)
        default_lam = 4 + int(3 * math.log(self.n_dims))
        self.lam = max(2, self.settings.popsize or default_lam)
        wide = self.settings.wide_sigma(self.n_dims)
        start_sigma = self.settings.initial_sigma(self.n_dims) if wide is None else wide
        self.dist = Distribution.start(self.x0, start_sigma)
        self.wide = wide is not None  # the search still steps wide (``wide_first_step``)
        self.restarts = 0
        self.tracked_x: list[np.ndarray] = []
        self.tracked_values: list[list[float]] = []
        self.mean_ids: list[int] = []  # tracked ids of the means since the last restart
        self.all_values: list[float] = []
        self.recent: list[tuple[np.ndarray, float]] = []  # the last trials, for the fall model
        self.candidates = np.zeros((0, self.n_dims))
        self.candidate_values: list[float | None] = []
        self.phase = "search"
        self.race: list[int] = []  # tracked ids still in the race
        self.race_round = 0
        self.race_total = 0  # trials the race may spend
        self.race_start_told = 0

    # -- tracked vectors and their estimates -----------------------------------------

    def _track(self, x: np.ndarray) -> int:
        x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
        for i, t in enumerate(self.tracked_x):
            if np.array_equal(t, x):
                return i
        self.tracked_x.append(x)
        self.tracked_values.append([])
        return len(self.tracked_x) - 1

    def _pooled(self) -> fall_model.Pooled:
        return fall_model.pool(self.tracked_values, self.settings.fall_below, self.all_values)

    def estimates(self) -> list[fall_model.Estimate]:
        """The fall-aware estimate of every tracked vector, in tracked order."""
        pooled = self._pooled()
        fb = self.settings.fall_below
        return [fall_model.estimate(v, fb, pooled) for v in self.tracked_values]

    # -- the state machine -------------------------------------------------------------

    def _record(self, key: Any, value: float) -> None:
        kind, idx = key
        self.all_values.append(value)
        if kind == "c":
            self.candidate_values[int(idx)] = value
            self.recent.append((self.candidates[int(idx)].copy(), value))
            self.recent = self.recent[-self.settings.fall_window_generations * self.lam :]
        else:
            self.tracked_values[int(idx)].append(value)

    def _advance(self) -> None:
        if self.phase == "search" and self.candidate_values:
            self._finish_generation()
        left = self.budget - self.n_told
        race_total = self._race_trials()
        if self.phase == "search" and (race_total == 0 or left >= race_total + self.lam + 1):
            self._start_generation()
            return
        if self.phase == "search":
            self._start_race(left)
        self._race_round()

    def _start_generation(self) -> None:
        """The mean first (the very first trial is the start gait), then lambda candidates."""
        mean_id = self._track(self.dist.m)
        self.mean_ids.append(mean_id)
        self._want(self.tracked_x[mean_id], ["t", mean_id])
        self.candidates = self.dist.sample(
            self.rng,
            self.lam,
            mirrored=self.settings.mirrored,
            two_point=self.settings.step_size == "tpa",
            walls=self.settings.walls,
        )
        self.candidate_values = [None] * self.lam
        for k, x in enumerate(self.candidates):
            self._want(x, ["c", k])

    def utilities(self, values: np.ndarray) -> np.ndarray:
        """What the candidates are ranked by: their expected fitness given one trial.

        Without a fall model (or before the window holds walks and falls) the trial
        itself. Otherwise a logistic fall model p(x) is fitted to the recent
        trials and, with mu_W, mu_F the window's mean walk and fall,
        u = (1 - p) y + p mu_F for a walk, u = (1 - p) mu_W + p y for a fall, p read at
        m + l (x - m) (``fall_lookahead``: l = 1 at the candidate itself).
        """
        fb = self.settings.fall_below
        if fb is None or not self.recent:
            return values
        xs = np.asarray([x for x, _ in self.recent])
        ys = np.asarray([y for _, y in self.recent])
        fell = (ys < fb).astype(float)
        if fell.min() == fell.max():
            return values
        mu_w = float(ys[fell == 0].mean())
        mu_f = float(ys[fell == 1].mean())
        scale = self.dist.sigma
        features = self._fall_features
        coef = fall_model.fit_fall_logit(features((xs - self.dist.m) / scale), fell)
        la = fall_lookahead(self.settings.fall_lookahead, self._search_progress())
        p = fall_model.fall_probability(
            coef, features(la * (self.candidates - self.dist.m) / scale)
        )
        walked = values >= fb
        return np.where(walked, (1 - p) * values + p * mu_f, (1 - p) * mu_w + p * values)

    def _search_progress(self) -> float:
        """The share of the search's trials (the budget less the race's) told so far."""
        return self.n_told / max(1, self.budget - self._race_trials())

    def _race_trials(self) -> int:
        """The trials the budget sets aside for the final race (0: no race)."""
        st = self.settings
        return int(
            round(race_share(st.race_fraction, self.budget, st.race_full_budget) * self.budget)
        )

    def _fall_features(self, z: np.ndarray) -> np.ndarray:
        """The fall model's inputs from positions ``z`` (n, N) in sigma units: ``z``
        itself, and with ``fall_model_radial`` also the standardised squared distance
        from the mean, (|z|^2 - N) / sqrt(2 N), so that falls all around the mean (a
        stable region the mean sits inside) need not be read as falls in one direction."""
        if not self.settings.fall_model_radial:
            return z
        n = z.shape[1]
        r2 = (np.sum(z**2, axis=1, keepdims=True) - n) / math.sqrt(2.0 * n)
        return np.hstack([z, r2])

    def _finish_generation(self) -> None:
        utilities = self.utilities(np.asarray(self.candidate_values, dtype=float))
        values = pairwise_selectable(utilities) if self.settings.mirrored else utilities
        self.dist.update(
            self.candidates,
            values,
            cma_params(self.n_dims, self.lam),
            self.settings.sigma_max,
            self.settings.mean_rate,
            two_point_values=utilities if self.settings.step_size == "tpa" else None,
        )
        if self.wide:
            self._narrow_if_candidates_fall()
        self.candidates = np.zeros((0, self.n_dims))
        self.candidate_values = []
        if self.dist.spread() < self.settings.restart_sigma:
            self._restart()

    def _narrow_if_candidates_fall(self) -> None:
        """After a generation of the wide start: narrow the step to the usual first
        step's scale (once) if the candidates fell clearly more often than the mean
        (:class:`RaceCMASettings`, ``wide_first_step``); stop asking after the first
        ``narrow_within_generations`` generations."""
        fb = self.settings.fall_below
        if fb is None or self.dist.generation > self.settings.narrow_within_generations:
            self.wide = False
            return
        mean_trials = [v for i in self.mean_ids for v in self.tracked_values[i]]
        mean_share = float(np.mean(np.asarray(mean_trials) < fb)) if mean_trials else 0.0
        candidate_share = float(np.mean(np.asarray(self.candidate_values, dtype=float) < fb))
        if candidate_share - mean_share >= self.settings.narrow_at_fall_excess:
            wide = self.settings.wide_sigma(self.n_dims)
            self.dist.sigma *= self.settings.initial_sigma(self.n_dims) / wide
            self.wide = False

    def _restart(self) -> None:
        """IPOP: double the population, start again from the best estimate (with the
        usual first step, not the wide one)."""
        m = self.recommend().x
        self.wide = False
        self.restarts += 1
        self.lam *= 2
        self.dist = Distribution.start(m, self.settings.initial_sigma(self.n_dims))
        self.mean_ids = []

    def _tail_average(self) -> np.ndarray:
        """Mean of the last half of this restart's means (noise averages out along them)."""
        ids = self.mean_ids[len(self.mean_ids) // 2 :]
        if not ids:
            return self.x0.copy()
        return np.mean([self.tracked_x[i] for i in ids], axis=0)

    def _start_race(self, left: int) -> None:
        self.phase = "race"
        self.race_total = left
        self.race_start_told = self.n_told
        entries = [self._track(self.x0), self._track(self._tail_average())]
        ests = self.estimates()
        by_value = sorted(
            (i for i in range(len(ests)) if ests[i].n_samples),
            key=lambda i: (-ests[i].value, i),
        )
        for i in by_value:
            if len(entries) >= self.settings.race_size:
                break
            if i not in entries:
                entries.append(i)
        self.race = list(dict.fromkeys(entries))
        self.race_round = 0

    def _race_round(self) -> None:
        """One round: equal samples for every entrant, then keep the better half."""
        if self.race_round > 0 and len(self.race) > 1:
            ests = self.estimates()
            ranked = sorted(self.race, key=lambda i: (-ests[i].value, i))
            self.race = ranked[: math.ceil(len(ranked) / 2)]
        rounds_left = race_rounds(len(self.race))
        spent = self.n_told - self.race_start_told
        left = self.race_total - spent
        if left <= 0:  # past the budget (a caller asking for more): keep sampling the best
            left = len(self.race)
        per_round = left if len(self.race) == 1 else math.ceil(left / rounds_left)
        each = max(1, per_round // len(self.race))
        for i in self.race:
            self._want(self.tracked_x[i], ["t", i], each)
        self.race_round += 1

    # -- protocol extras -----------------------------------------------------------------

    def recommend(self) -> Recommendation:
        """The best estimate among the race's survivors once it has begun; before, among
        tracked vectors with >= ``min_recommend_samples`` trials (all, if none has).

        Comes with its standard error; ``estimates()`` adds the fall probability.
        """
        ests = self.estimates()
        if self.phase == "race":
            ids = list(self.race)
        else:
            ids = [i for i, e in enumerate(ests) if e.n_samples >= self.min_recommend_samples]
            ids = ids or [i for i, e in enumerate(ests) if e.n_samples]
        if not ids:
            return Recommendation(self.x0.copy(), math.nan, 0)
        best = max(ids, key=lambda i: (ests[i].value, -i))
        e = ests[best]
        return Recommendation(self.tracked_x[best].copy(), e.value, e.n_samples, e.std_error)

    def race_begins(self) -> int | None:
        """The trial (0-based) at which the race will begin, if the search goes on as it
        is (a restart doubles the generation); None without a race.

        The search runs whole generations of lambda + 1 trials while the trials left
        hold another generation and the race; the race takes all the rest.
        """
        race = self._race_trials()
        if race == 0:
            return None
        if self.phase == "race":
            return self.race_start_told
        told = self.n_told + len(self._queue) + len(self._pending)  # the generation's end
        while self.budget - told >= race + self.lam + 1:
            told += self.lam + 1
        return told

    def stage(self) -> str:
        """The search (its step size, when the race begins) or the race (its round, the
        gaits left in it), for the person running the trials."""
        if self.phase == "search":
            begins = self.race_begins()
            tail = (
                ""
                if begins is None
                else f"; from trial {begins + 1} on, a race walks the best gaits found again "
                "to choose the one it recommends"
            )
            return (
                f"searching around the mean gait (CMA-ES, {self.lam} candidates and the mean "
                f"per generation, step size {self.dist.sigma:.3f} of each range){tail}"
            )
        rounds = self.race_round - 1 + race_rounds(len(self.race))
        left = self.race_total - (self.n_told - self.race_start_told)
        return (
            f"racing to choose the recommendation: round {self.race_round} of {rounds}, "
            f"{len(self.race)} {'gait' if len(self.race) == 1 else 'gaits'} left, walked "
            f"again in turn ({max(0, left)} race trials left)"
        )

    def _fallback_x(self) -> np.ndarray:
        return self.x0.copy()

    def _algo_state(self) -> dict[str, Any]:
        return {
            "settings": asdict(self.settings),
            "budget": self.budget,
            "x0": self.x0.tolist(),
            "lam": self.lam,
            "dist": self.dist.to_json(),
            "wide": self.wide,
            "restarts": self.restarts,
            "tracked_x": [x.tolist() for x in self.tracked_x],
            "tracked_values": [list(v) for v in self.tracked_values],
            "mean_ids": list(self.mean_ids),
            "all_values": list(self.all_values),
            "recent": [[x.tolist(), y] for x, y in self.recent],
            "candidates": self.candidates.tolist(),
            "candidate_values": list(self.candidate_values),
            "phase": self.phase,
            "race": list(self.race),
            "race_round": self.race_round,
            "race_total": self.race_total,
            "race_start_told": self.race_start_told,
        }

    def _load_algo_state(self, s: dict[str, Any]) -> None:
        settings = dict(s["settings"])
        if RaceCMASettings(**settings) != self.settings:  # a state from before a field
            raise ValueError(
                f"state has settings {settings}, optimiser has {asdict(self.settings)}"
            )
        self.budget = int(s["budget"])
        self.x0 = np.asarray(s["x0"], dtype=float)
        self.lam = int(s["lam"])
        self.dist = Distribution.from_json(s["dist"])
        self.wide = bool(s.get("wide", False))  # states from before the wide start
        self.restarts = int(s["restarts"])
        self.tracked_x = [np.asarray(x, dtype=float) for x in s["tracked_x"]]
        self.tracked_values = [[float(v) for v in vs] for vs in s["tracked_values"]]
        self.mean_ids = [int(i) for i in s["mean_ids"]]
        self.all_values = [float(v) for v in s["all_values"]]
        self.recent = [(np.asarray(x, dtype=float), float(y)) for x, y in s["recent"]]
        self.candidates = np.asarray(s["candidates"], dtype=float).reshape(-1, self.n_dims)
        self.candidate_values = [None if v is None else float(v) for v in s["candidate_values"]]
        self.phase = str(s["phase"])
        self.race = [int(i) for i in s["race"]]
        self.race_round = int(s["race_round"])
        self.race_total = int(s["race_total"])
        self.race_start_told = int(s["race_start_told"])
