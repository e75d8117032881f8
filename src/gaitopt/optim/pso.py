"""Particle Swarm Optimisation (Kennedy and Eberhart) with the paper's restart (Sec. VII-B).

One iteration:

1. Every particle's position ``x^i`` is evaluated ``samples_per_vector`` (3) times;
   the mean is its fitness. Personal best ``p^i`` and global best ``p^g`` (the best
   personal best of the current swarm) are replaced only on a strictly higher mean;
   each best keeps the mean and the sample count it rests on.
2. Convergence test: ``q = sum_i |x^i - p^g|`` (Euclidean norm) over the evaluated
   positions; ``q < tau`` restarts with a fresh uniform swarm (positions U[0, 1]^N,
   zero velocities, bests forgotten). The best vector ever seen stays the
   episode's record (:meth:`PSO.recommend`); the best global best the swarm ever held
   is PSO's own output (:meth:`PSO.own_recommendation`).
3. Otherwise ``v <- w v + c1 chi1 (p^i - x) + c2 chi2 (p^g - x)`` with chi1, chi2
   drawn U[0, 1] per particle and per dimension, ``x <- x + v``.

Decisions on what the paper leaves open (also in ``docs/optimizers.md``):

- **Initial velocity**: zero at start and at every restart (the first move is
  pure attraction to the bests).
- **Boundaries**: a position leaving [0, 1] is clipped onto the wall and that
  velocity component is set to zero (:func:`clip_to_box`).
- **x0** is not used by default: the swarm starts random, as in the paper. With
  ``start_spread`` > 0 (and a start vector, ``start = "hand-tuned"``) the first swarm
  is seeded around x0 instead: particle 0 at x0, the others at x0 plus Gaussian
  noise of that standard deviation per dimension, clipped to the box
  (:func:`seeded_swarm`); restarts stay uniform, as in the paper.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from gaitopt.optim.base import (
    IDENTITY,
    OMIT_DEFAULT,
    BatchOptimizer,
    Recommendation,
    check_positive_int,
    check_unit_vector,
)


@dataclass(frozen=True)
class PSOSettings:
    """PSO settings, named as in the paper. Defaults are "PSO 2" (Sec. VIII-A).

    Attributes:
        J: number of particles.
        w: inertia weight.
        c1: weight of the attraction to the personal best.
        c2: weight of the attraction to the global best.
        tau: restart threshold on q (sum of the particles' Euclidean distances to
            p^g, in units of the box).
        samples_per_vector: trials averaged for a particle's fitness.
        start_spread: 0 (the paper's): the first swarm is uniform in the box; > 0: it
            is seeded around the start vector with this standard deviation (units of
            the box). Left out of a run's identity at 0, so runs from before it keep
            theirs.
    """

    J: int = 20
    w: float = 0.3
    c1: float = 0.5
    c2: float = 0.5
    tau: float = 0.3
    samples_per_vector: int = 3
    start_spread: float = field(default=0.0, metadata={IDENTITY: OMIT_DEFAULT})

    def __post_init__(self) -> None:
        check_positive_int(self.J, "J")
        check_positive_int(self.samples_per_vector, "samples_per_vector")
        for name in ("w", "c1", "c2", "tau", "start_spread"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
            if v < 0:
                raise ValueError(f"{name} must be >= 0, got {v}")


PRESETS: dict[str, PSOSettings] = {
    "pso1": PSOSettings(J=10, c1=1.0, c2=1.0, tau=0.3, w=0.3),
    "pso2": PSOSettings(J=20, c1=0.5, c2=0.5, tau=0.3, w=0.3),
}
DEFAULT_PRESET = "pso2"


# ------------------------------------------------------------------ the maths


def pso_velocity(
    v: np.ndarray,
    x: np.ndarray,
    p: np.ndarray,
    p_g: np.ndarray,
    chi1: np.ndarray,
    chi2: np.ndarray,
    *,
    w: float,
    c1: float,
    c2: float,
) -> np.ndarray:
    """``w v + c1 chi1 (p - x) + c2 chi2 (p_g - x)``.

    Shapes: v, x, p, chi1, chi2 (J, N); p_g (N,). Returns (J, N).
    """
    return w * v + c1 * chi1 * (p - x) + c2 * chi2 * (p_g[None, :] - x)


def clip_to_box(x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clip positions (J, N) to [0, 1]; zero the velocity components that were clipped."""
    clipped = np.clip(x, 0.0, 1.0)
    v = np.where(clipped != x, 0.0, v)
    return clipped, v


def seeded_swarm(
    x0: np.ndarray, n_particles: int, spread: float, rng: np.random.Generator
) -> np.ndarray:
    """A swarm around ``x0`` (N,): particle 0 at x0, the others at x0 plus N(0, spread^2)
    per dimension, clipped to [0, 1]. Returns (n_particles, N)."""
    x = np.clip(x0[None, :] + rng.normal(0.0, spread, size=(n_particles, x0.size)), 0.0, 1.0)
    x[0] = x0
    return x


def swarm_spread(x: np.ndarray, p_g: np.ndarray) -> float:
    """``q_PSO = sum_i |x^i - p^g|``: Euclidean distances (J, N) -> scalar."""
    return float(np.linalg.norm(x - p_g[None, :], axis=1).sum())


# ------------------------------------------------------------------ the state


class PSO(BatchOptimizer):
    """PSO with restart as an ask/tell optimiser; one batch = J * samples trials."""

    kind = "pso"

    def __init__(
        self,
        n_dims: int,
        *,
        seed: int,
        settings: PSOSettings | None = None,
        x0: np.ndarray | None = None,
    ) -> None:
        """``x0`` (N,) in [0, 1]: the start vector; used only where the settings'
        ``start_spread`` is > 0, and required there.

        Raises:
            ValueError: ``start_spread`` > 0 without ``x0``, or a bad ``x0``.
        """
        super().__init__(n_dims, seed=seed)
        self.settings = settings or PRESETS[DEFAULT_PRESET]
        self.x0 = check_unit_vector(x0, n_dims)
        if self.settings.start_spread > 0.0 and self.x0 is None:
            raise ValueError("start_spread > 0 seeds the swarm around a start vector: give x0")
        self.min_recommend_samples = self.settings.samples_per_vector
        J, N = self.settings.J, self.n_dims
        self.x = np.zeros((J, N))
        self.v = np.zeros((J, N))
        self.p = np.zeros((J, N))
        self.p_val = np.full(J, -np.inf)
        self.p_n = np.zeros(J, dtype=int)
        self._sum = np.zeros(J)
        self._n = np.zeros(J, dtype=int)
        self.started = False
        self.restarts = 0
        self.iteration = 0
        #: the best global best held so far, across restarts: (x (N,), mean, samples).
        self.record: tuple[np.ndarray, float, int] | None = None

    @property
    def g_index(self) -> int:
        """Index of the particle holding the swarm's global best (first on ties)."""
        return int(np.argmax(self.p_val))

    def _new_swarm(self, *, first: bool = False) -> None:
        J, N = self.settings.J, self.n_dims
        if first and self.settings.start_spread > 0.0 and self.x0 is not None:
            self.x = seeded_swarm(self.x0, J, self.settings.start_spread, self.rng)
        else:
            self.x = self.rng.uniform(0.0, 1.0, size=(J, N))
        self.v = np.zeros((J, N))
        self.p = self.x.copy()
        self.p_val = np.full(J, -np.inf)
        self.p_n = np.zeros(J, dtype=int)

    def _advance(self) -> None:
        st = self.settings
        if not self.started:
            self._new_swarm(first=True)
            self.started = True
        else:
            means = self._sum / self._n
            better = means > self.p_val
            self.p[better] = self.x[better]
            self.p_val[better] = means[better]
            self.p_n[better] = self._n[better]
            p_g = self.p[self.g_index]
            self._keep_record()
            self.iteration += 1
            if swarm_spread(self.x, p_g) < st.tau:
                self.restarts += 1
                self._new_swarm()
            else:
                chi1 = self.rng.uniform(0.0, 1.0, size=self.x.shape)
                chi2 = self.rng.uniform(0.0, 1.0, size=self.x.shape)
                v = pso_velocity(
                    self.v, self.x, self.p, p_g, chi1, chi2, w=st.w, c1=st.c1, c2=st.c2
                )
                self.x, self.v = clip_to_box(self.x + v, v)
        self._sum = np.zeros(st.J)
        self._n = np.zeros(st.J, dtype=int)
        for i in range(st.J):
            self._want(self.x[i], i, st.samples_per_vector)

    def _keep_record(self) -> None:
        """Keep the swarm's global best as the record where its mean is strictly higher."""
        g = self.g_index
        if math.isfinite(self.p_val[g]) and (self.record is None or self.p_val[g] > self.record[1]):
            self.record = (self.p[g].copy(), float(self.p_val[g]), int(self.p_n[g]))

    def own_recommendation(self) -> Recommendation:
        """PSO's own output: the global best p^g, the best personal best by the mean of
        the trials it was judged on (not merged with other trials of the same vector),
        over every swarm since the start (a restart forgets the bests; the record stays).
        A generation whose trials are all told counts, as the next ask would count it;
        one partly told does not (its means are not formed yet). The state is not
        changed. Before any generation is told: the first particle, (NaN, 0)."""
        best = self.record
        st = self.settings
        full = self._n >= st.samples_per_vector
        if self.started and not self._pending and not self._queue and np.any(full):
            means = np.where(full, self._sum / np.maximum(self._n, 1), -np.inf)
            better = means > self.p_val
            p_val = np.where(better, means, self.p_val)
            g = int(np.argmax(p_val))
            if math.isfinite(p_val[g]) and (best is None or p_val[g] > best[1]):
                x = self.x[g] if better[g] else self.p[g]
                n = self._n[g] if better[g] else self.p_n[g]
                best = (x.copy(), float(p_val[g]), int(n))
        if best is None:
            x = self.x[0].copy() if self.started else np.full(self.n_dims, 0.5)
            return Recommendation(x, math.nan, 0)
        return Recommendation(best[0].copy(), best[1], best[2])

    def stage(self) -> str:
        """The generation, the swarm and its restarts, in words."""
        st = self.settings
        restarts = {0: "no restart yet", 1: "1 restart"}.get(
            self.restarts, f"{self.restarts} restarts"
        )
        return (
            f"PSO generation {self.iteration + 1}: {st.J} particles, "
            f"{st.samples_per_vector} trials each ({restarts}: a new random swarm once the "
            f"particles' distances to the best add up to less than {st.tau:g})"
        )

    def _record(self, key: Any, value: float) -> None:
        self._sum[int(key)] += value
        self._n[int(key)] += 1

    def _algo_state(self) -> dict[str, Any]:
        return {
            "settings": asdict(self.settings),
            "x": self.x.tolist(),
            "v": self.v.tolist(),
            "p": self.p.tolist(),
            "p_val": [None if not math.isfinite(z) else z for z in self.p_val.tolist()],
            "p_n": self.p_n.tolist(),
            "sum": self._sum.tolist(),
            "n": self._n.tolist(),
            "started": self.started,
            "restarts": self.restarts,
            "iteration": self.iteration,
            "record": None
            if self.record is None
            else [self.record[0].tolist(), self.record[1], self.record[2]],
        }

    def _load_algo_state(self, state: dict[str, Any]) -> None:
        self.settings = PSOSettings(**state["settings"])
        self.min_recommend_samples = self.settings.samples_per_vector
        shape = (self.settings.J, self.n_dims)
        self.x = np.asarray(state["x"], dtype=float).reshape(shape)
        self.v = np.asarray(state["v"], dtype=float).reshape(shape)
        self.p = np.asarray(state["p"], dtype=float).reshape(shape)
        self.p_val = np.array([-np.inf if z is None else z for z in state["p_val"]], dtype=float)
        self.p_n = np.asarray(state["p_n"], dtype=int)
        self._sum = np.asarray(state["sum"], dtype=float)
        self._n = np.asarray(state["n"], dtype=int)
        self.started = bool(state["started"])
        self.restarts = int(state["restarts"])
        self.iteration = int(state["iteration"])
        record = state.get("record")  # absent in the states of runs stored before it
        self.record = (
            None
            if record is None
            else (np.asarray(record[0], dtype=float), float(record[1]), int(record[2]))
        )
        if record is None and "record" not in state and np.any(np.isfinite(self.p_val)):
            self._keep_record()  # the best of the current swarm: all such a state holds
