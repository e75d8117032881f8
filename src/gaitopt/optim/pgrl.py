"""Policy Gradient Reinforcement Learning (Kohl and Stone 2004) with the paper's extensions.

One iteration (Sec. VII-A):

1. With sequential sampling, the current policy ``x_pi`` is sampled
   ``policy_samples`` times; their mean is ``z_pi`` (these trials count).
2. ``B`` test policies ``x^i = x_pi + eps * o^i`` with every ``o^i_j`` drawn
   uniformly from {-1, 0, +1}; each is clipped to the box.
3. Each test policy is evaluated: ``samples_per_vector`` times (plain PGRL), or
   by Algorithm 1 (sequential sampling) against ``z_pi``.
4. Per dimension the mean fitness of the -eps / 0 / +eps groups gives the
   adjustment ``a`` (:func:`pgrl_adjustment`), and
   ``x_pi <- clip(x_pi + step * a / |a|)`` with ``step = eta * unit``
   (:func:`step_length`); ``eta`` follows the schedule :func:`step_size`.

Decisions on what the paper leaves open (also in ``docs/optimizers.md``):

- **Unit of eta** (``eta_unit``): default ``"eps-diagonal"``: a step of eta = 1
  is as long as a test policy's disturbance with every coordinate at +-eps, i.e.
  step length = eta * eps * sqrt(N) (eta * eps per coordinate when the step is
  spread evenly). Also selectable: ``"eps"`` (length eta * eps), ``"box"`` (the
  literal reading, length eta in units of the box side: eta = 0.7 moves 70 % of
  the box) and ``"diagonal"`` (length eta * sqrt(N)). The default was chosen by a
  measurement on the synthetic cliff problem (``docs/optimizers.md``): the
  literal reading jumps over the cliff in its first step and never improves on
  the start; on the gait the measurement is still to do.
- **z_pi**: the current policy is sampled ``policy_samples = 3`` times at the start
  of every iteration when sequential sampling is on; those trials count against
  the budget and are part of the evaluation counter ``s`` of the step schedule.
  Plain PGRL (no sequential sampling) does not sample the policy, as Kohl and Stone.
- **Algorithm 1** uses an absolute threshold ``nu`` and at most ``M = 3`` samples
  (the paper gives no M; three is what it replaces). As printed, the algorithm
  returns ``m = M - 1`` after taking M samples; we report the true count M.
- **Boundaries**: test policies and the updated policy are clipped to [0, 1]^N.
  A test policy keeps the group of its *drawn* offset even when clipping cancels
  it (a policy on the wall then compares its -eps group, which equals its 0 group
  there, with its +eps group, so it can still move away from the wall).
- **Empty groups**: a dimension where any of the three groups is empty is not moved.
- **Recommendation**: the vector of best mean among those with at least three
  trials (policies with their z_pi samples, and test policies sampled three times).
  Its own output (:meth:`PGRL.own_recommendation`) is the current policy.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np

from gaitopt.optim.base import (
    BatchOptimizer,
    Recommendation,
    check_positive_int,
    check_unit_vector,
)

EtaUnit = Literal["eps", "eps-diagonal", "box", "diagonal"]
ETA_UNITS: tuple[str, ...] = ("eps", "eps-diagonal", "box", "diagonal")


@dataclass(frozen=True)
class PGRLSettings:
    """PGRL settings, named as in the paper. Defaults are "PGRL 2" (Sec. VIII-A).

    Attributes:
        B: test policies per iteration.
        eps: disturbance of a test policy coordinate, in units of the box [0, 1].
        eta_max: step size until ``g`` evaluations (unit: ``eta_unit``).
        eta_min: step size reached at the budget S. ``eta_min == eta_max`` is a
            fixed step (no adaptive step size).
        g: evaluations (trials) after which eta starts to fall.
        eta_unit: what eta is measured in, see the module docstring.
        sequential_sampling: Algorithm 1 instead of ``samples_per_vector`` samples.
        nu: Algorithm 1's absolute fitness-difference threshold.
        M: Algorithm 1's maximum number of samples per test policy.
        samples_per_vector: samples per test policy without sequential sampling.
        policy_samples: samples of the current policy per iteration (z_pi); must be
            >= 1 with sequential sampling.
    """

    B: int = 10
    eps: float = 0.015
    eta_max: float = 0.7
    eta_min: float = 0.3
    g: int = 100
    eta_unit: str = "eps-diagonal"
    sequential_sampling: bool = True
    nu: float = 0.015
    M: int = 3
    samples_per_vector: int = 3
    policy_samples: int = 3

    def __post_init__(self) -> None:
        for name in ("B", "M", "samples_per_vector"):
            check_positive_int(getattr(self, name), name)
        for name in ("g", "policy_samples"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"{name} must be an integer >= 0, got {v!r}")
        for name in ("eps", "eta_max", "eta_min", "nu"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
        if not 0.0 < self.eps < 1.0:
            raise ValueError(f"eps must be in (0, 1), got {self.eps}")
        if not 0.0 <= self.eta_min <= self.eta_max:
            raise ValueError(
                f"need 0 <= eta_min <= eta_max, got eta_min={self.eta_min}, eta_max={self.eta_max}"
            )
        if self.nu < 0:
            raise ValueError(f"nu must be >= 0, got {self.nu}")
        if self.eta_unit not in ETA_UNITS:
            raise ValueError(
                f"eta_unit must be one of {', '.join(ETA_UNITS)}; got {self.eta_unit!r}"
            )
        if not isinstance(self.sequential_sampling, bool):
            raise ValueError(
                f"sequential_sampling must be true or false, got {self.sequential_sampling!r}"
            )
        if self.sequential_sampling and self.policy_samples < 1:
            raise ValueError(
                "sequential sampling needs policy_samples >= 1 (it compares with z_pi)"
            )


#: Sec. VIII-A and Fig. 3. "No adaptive step size" keeps eta at eta_max (= 0.7).
PRESETS: dict[str, PGRLSettings] = {
    # Kohl and Stone: three samples per test policy, fixed step, policy not sampled.
    "pgrl": PGRLSettings(sequential_sampling=False, eta_min=0.7, policy_samples=0),
    "pgrl-ss": PGRLSettings(sequential_sampling=True, eta_min=0.7),
    "pgrl-as": PGRLSettings(sequential_sampling=False, eta_min=0.3, policy_samples=0),
    "pgrl-ss-as": PGRLSettings(sequential_sampling=True, eta_min=0.3),
    "pgrl1": PGRLSettings(eta_max=0.7, eta_min=0.1, g=100),
    "pgrl2": PGRLSettings(eta_max=0.7, eta_min=0.3, g=100),
}
DEFAULT_PRESET = "pgrl2"


# ------------------------------------------------------------------ the maths


def step_size(s: int, *, eta_max: float, eta_min: float, g: int, S: int) -> float:
    """The adaptive step size after ``s`` evaluations of a budget of ``S``.

    eta = eta_max while s < g, then falls linearly to eta_min at s = S (held there
    beyond S). With ``g >= S`` it stays eta_max.
    """
    if s < g or S <= g:
        return float(eta_max)
    frac = min(1.0, (s - g) / (S - g))
    return float(eta_max - frac * (eta_max - eta_min))


def step_length(eta: float, *, unit: str, eps: float, n_dims: int) -> float:
    """Euclidean length of one PGRL step in the unit box for step size ``eta``."""
    if unit == "eps":
        return eta * eps
    if unit == "eps-diagonal":
        return eta * eps * math.sqrt(n_dims)
    if unit == "box":
        return eta
    if unit == "diagonal":
        return eta * math.sqrt(n_dims)
    raise ValueError(f"unknown eta unit {unit!r}; known: {', '.join(ETA_UNITS)}")


def pgrl_adjustment(offsets: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Kohl and Stone's adjustment vector.

    Args:
        offsets: shape (B, N), entries in {-1, 0, +1}: the drawn sign of each test
            policy's disturbance per dimension.
        values: shape (B,), the (mean) fitness of each test policy.

    Returns:
        ``a``, shape (N,): per dimension 0 when the 0 group's mean beats both the
        + and the - group's strictly, or when any group is empty; otherwise
        mean(+) - mean(-).
    """
    offsets = np.asarray(offsets)
    values = np.asarray(values, dtype=float)
    if offsets.ndim != 2 or values.shape != (offsets.shape[0],):
        raise ValueError(
            f"offsets (B, N) and values (B,) expected, got {offsets.shape}, {values.shape}"
        )
    a = np.zeros(offsets.shape[1])
    for j in range(offsets.shape[1]):
        groups = [values[offsets[:, j] == sign] for sign in (-1, 0, 1)]
        if any(len(gr) == 0 for gr in groups):
            continue
        z_minus, z_zero, z_plus = (float(gr.mean()) for gr in groups)
        if z_zero > z_plus and z_zero > z_minus:
            continue
        a[j] = z_plus - z_minus
    return a


def pgrl_step(x_pi: np.ndarray, a: np.ndarray, length: float) -> np.ndarray:
    """``clip(x_pi + length * a / |a|)`` to [0, 1]^N; ``x_pi`` unchanged when a = 0."""
    norm = float(np.linalg.norm(a))
    if norm == 0.0:
        return np.array(x_pi, dtype=float)
    return np.clip(x_pi + length * np.asarray(a) / norm, 0.0, 1.0)


def needs_another_sample(mean: float, m: int, z_pi: float, *, nu: float, M: int) -> bool:
    """Algorithm 1's test: sample again while |mean - z_pi| <= nu and m < M."""
    return m < M and not abs(mean - z_pi) > nu


# ------------------------------------------------------------------ the state


class PGRL(BatchOptimizer):
    """PGRL as an ask/tell optimiser (see the module docstring for the rules).

    Batches: the policy's ``policy_samples`` trials; then the test policies' trials
    (all ``B * samples_per_vector`` at once, or with sequential sampling one round
    of one sample per still-undecided test policy at a time).
    """

    kind = "pgrl"

    def __init__(
        self,
        n_dims: int,
        *,
        budget: int,
        seed: int,
        x0: np.ndarray | None = None,
        settings: PGRLSettings | None = None,
    ) -> None:
        super().__init__(n_dims, seed=seed)
        self.settings = settings or PRESETS[DEFAULT_PRESET]
        self.budget = check_positive_int(budget, "budget")
        x0 = check_unit_vector(x0, self.n_dims)
        self.x_pi = x0 if x0 is not None else np.full(self.n_dims, 0.5)
        self.phase = "start"  # start -> policy -> tests -> (policy | tests) ...
        self.iteration = 0
        self._pi_sum = 0.0
        self._pi_n = 0
        self.z_pi = math.nan
        self.offsets = np.zeros((0, self.n_dims), dtype=int)
        self._t_sum = np.zeros(0)
        self._t_n = np.zeros(0, dtype=int)
        #: one entry per finished iteration: z_pi, eta, |a|, step length, trials so far.
        self.history: list[dict[str, Any]] = []

    # -- the state machine -----------------------------------------------------------

    def _advance(self) -> None:
        st = self.settings
        if self.phase == "tests":
            if st.sequential_sampling and self._queue_more_samples():
                return
            self._update_policy()
        if self.phase in ("start", "tests") and st.policy_samples > 0:
            self.phase = "policy"
            self._pi_sum, self._pi_n = 0.0, 0
            self._want(self.x_pi, ["pi"], st.policy_samples)
            return
        # phase "policy" finished (or no policy samples): the test policies
        self.z_pi = self._pi_sum / self._pi_n if self._pi_n else math.nan
        self.offsets = self._draw_offsets()
        self._t_sum = np.zeros(st.B)
        self._t_n = np.zeros(st.B, dtype=int)
        first = 1 if st.sequential_sampling else st.samples_per_vector
        for i in range(st.B):
            self._want(self.test_policy(i), ["t", i], first)
        self.phase = "tests"

    def _draw_offsets(self) -> np.ndarray:
        """The signs o^i_j, shape (B, N), uniform on {-1, 0, +1}."""
        return self.rng.integers(-1, 2, size=(self.settings.B, self.n_dims))

    def _queue_more_samples(self) -> bool:
        """Algorithm 1: one more sample of every test policy still too close to z_pi."""
        st = self.settings
        more = False
        for i in range(st.B):
            mean = self._t_sum[i] / self._t_n[i]
            if needs_another_sample(mean, int(self._t_n[i]), self.z_pi, nu=st.nu, M=st.M):
                self._want(self.test_policy(i), ["t", i])
                more = True
        return more

    def _step(self) -> tuple[np.ndarray, np.ndarray, float, float]:
        """The step the finished test policies decide, without taking it: (new x_pi of
        shape (N,), the adjustment a of shape (N,), eta, step length)."""
        st = self.settings
        means = self._t_sum / self._t_n
        a = pgrl_adjustment(self.offsets, means)
        eta = step_size(self.n_told, eta_max=st.eta_max, eta_min=st.eta_min, g=st.g, S=self.budget)
        length = step_length(eta, unit=st.eta_unit, eps=st.eps, n_dims=self.n_dims)
        return pgrl_step(self.x_pi, a, length), a, eta, length

    def _tests_finished(self) -> bool:
        """Whether every trial of the iteration's test policies is told and none needs
        another sample: the next ask steps the policy."""
        if self.phase != "tests" or self._queue or self._pending or not len(self._t_n):
            return False
        if np.any(self._t_n == 0):
            return False
        if not self.settings.sequential_sampling:
            return True
        st = self.settings
        return not any(
            needs_another_sample(
                self._t_sum[i] / self._t_n[i], int(self._t_n[i]), self.z_pi, nu=st.nu, M=st.M
            )
            for i in range(st.B)
        )

    def own_recommendation(self) -> Recommendation:
        """PGRL's own output (Kohl and Stone): the current policy x_pi, the vector it
        steps from, after the step its told trials already decide (where the iteration's
        test policies are all told, the step the next ask would take; the state is not
        changed). Its mean and count are those of the trials of that very vector (NaN and
        0 for a policy not sampled yet: plain PGRL never samples it)."""
        x = self._step()[0] if self._tests_finished() else self.x_pi.copy()
        mean, n = self.archive.stats(x)
        return Recommendation(x, mean, n)

    def _update_policy(self) -> None:
        self.x_pi, a, eta, length = self._step()
        self.history.append(
            {
                "iteration": self.iteration,
                "z_pi": None if math.isnan(self.z_pi) else self.z_pi,
                "eta": eta,
                "norm_a": float(np.linalg.norm(a)),
                "step": length if np.any(a) else 0.0,
                "test_samples": self._t_n.tolist(),
                "trials": self.n_told,
            }
        )
        self.iteration += 1

    def stage(self) -> str:
        """The iteration, what its trials are for, and the last step, in words."""
        st = self.settings
        if self.phase == "policy":
            what = f"the current policy, {st.policy_samples} trials (z_pi)"
        elif self.phase == "tests":
            what = (
                f"{st.B} test policies around the current one (each parameter moved by "
                f"-{st.eps:g}, 0 or +{st.eps:g} of its range)"
            )
        else:
            what = "about to begin at the start gait"
        last = self.history[-1] if self.history else None
        step = (
            ""
            if last is None
            else f"; the last step moved the policy {last['step']:.4f} (eta {last['eta']:.2f})"
        )
        return f"PGRL iteration {self.iteration + 1}: {what}{step}"

    def test_policy(self, i: int) -> np.ndarray:
        """Test policy ``i`` of the current iteration, shape (N,), clipped to the box."""
        return np.clip(self.x_pi + self.settings.eps * self.offsets[i], 0.0, 1.0)

    def _record(self, key: Any, value: float) -> None:
        if key[0] == "pi":
            self._pi_sum += value
            self._pi_n += 1
        else:
            i = int(key[1])
            self._t_sum[i] += value
            self._t_n[i] += 1

    def _fallback_x(self) -> np.ndarray:
        return self.x_pi.copy()

    # -- state ---------------------------------------------------------------------

    def _algo_state(self) -> dict[str, Any]:
        return {
            "settings": asdict(self.settings),
            "budget": self.budget,
            "x_pi": self.x_pi.tolist(),
            "phase": self.phase,
            "iteration": self.iteration,
            "pi_sum": self._pi_sum,
            "pi_n": self._pi_n,
            "z_pi": None if math.isnan(self.z_pi) else self.z_pi,
            "offsets": self.offsets.tolist(),
            "t_sum": self._t_sum.tolist(),
            "t_n": self._t_n.tolist(),
            "history": self.history,
        }

    def _load_algo_state(self, state: dict[str, Any]) -> None:
        self.settings = PGRLSettings(**state["settings"])
        self.budget = int(state["budget"])
        self.x_pi = np.asarray(state["x_pi"], dtype=float)
        self.phase = state["phase"]
        self.iteration = int(state["iteration"])
        self._pi_sum = float(state["pi_sum"])
        self._pi_n = int(state["pi_n"])
        self.z_pi = math.nan if state["z_pi"] is None else float(state["z_pi"])
        self.offsets = np.asarray(state["offsets"], dtype=int).reshape(-1, self.n_dims)
        self._t_sum = np.asarray(state["t_sum"], dtype=float)
        self._t_n = np.asarray(state["t_n"], dtype=int)
        self.history = list(state["history"])
