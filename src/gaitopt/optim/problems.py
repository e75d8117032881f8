"""Synthetic noisy problems on [0, 1]^N for checking optimisers without the simulator.

Every problem is maximised and has two faces:

- ``problem(x, rng) -> float``: one noisy trial, noise drawn from ``rng`` only;
- ``problem.value(x) -> float``: the noise-free counterpart, the *expected* trial
  value, used to score recommendations.

``x`` has shape (N,) with entries in [0, 1]. ``problem.x_init`` is a start vector
playing the role of the hand-tuned gait. Problems are frozen dataclasses of plain
numbers, so they pickle into worker processes.

The **cliff** problem mimics the gait fitness ``f(d, v)`` (Sec. VI): inside a ball
of radius ``R`` around ``x_init`` the robot "walks" and a trial is
``1 + speed(x) + noise`` (the ``v / v_max + 1`` case); outside it "falls" and a
trial lands in the low band ``speed(x) * reach(x) * U(0, 1)`` (the
``v/v_max * d/d_exp`` case, falling later the closer to stable). The fall
probability rises from 0 to 1 across the ball's edge over a width ``edge``.
The speed peaks beyond the edge, so the best expected value lies just inside the
cliff, as fast gaits lie next to falling ones. Uniform random vectors almost all
fall (about 1 % of them walk at N = 8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitopt.names import closest
from gaitopt.names import unknown as unknown_name


def _pattern(n: int, phase: float) -> np.ndarray:
    """A fixed, irregular vector in [-1, 1]^n (no randomness, same for every run)."""
    return np.cos(phase + 2.3 * np.arange(n))


def _unit_pattern(n: int, phase: float) -> np.ndarray:
    """:func:`_pattern` scaled to unit length: a fixed direction in R^n."""
    d = _pattern(n, phase)
    return d / np.linalg.norm(d)


def _start_near_centre(n: int) -> np.ndarray:
    """The start vector of the cliff-like problems: near the box's centre, not on it."""
    return 0.5 + 0.08 * _pattern(n, 0.7)


def _geometric_axes(longest: float, ratio: float, n: int) -> np.ndarray:
    """Semi-axes from ``longest`` down to ``longest / ratio`` in geometric steps, (n,)."""
    return longest * ratio ** (-np.arange(n) / max(1, n - 1))


def _check_x(x: np.ndarray, n_dims: int) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.shape != (n_dims,):
        raise ValueError(f"x must have shape ({n_dims},), got {x.shape}")
    return x


@dataclass(frozen=True)
class Problem:
    """Base of the synthetic problems: ``n_dims`` and additive Gaussian noise ``noise_sd``."""

    n_dims: int
    noise_sd: float = 0.0

    name = "problem"

    def __post_init__(self) -> None:
        if isinstance(self.n_dims, bool) or not isinstance(self.n_dims, int) or self.n_dims < 1:
            raise ValueError(f"n_dims must be an integer >= 1, got {self.n_dims!r}")

    @property
    def x_init(self) -> np.ndarray:
        """The start vector (the "hand-tuned" one), shape (N,)."""
        return np.full(self.n_dims, 0.5)

    def value(self, x: np.ndarray) -> float:
        """Noise-free (expected) value at ``x``, shape (N,)."""
        raise NotImplementedError

    def __call__(self, x: np.ndarray, rng: np.random.Generator) -> float:
        """One noisy trial at ``x``."""
        v = self.value(x)
        if self.noise_sd > 0:
            v += self.noise_sd * float(rng.standard_normal())
        return v


@dataclass(frozen=True)
class Sphere(Problem):
    """``-sum_j (x_j - c_j)^2``, optimum 0 at c = 0.5 + 0.3 * pattern."""

    name = "sphere"

    @property
    def optimum(self) -> np.ndarray:
        return 0.5 + 0.3 * _pattern(self.n_dims, 0.4)

    def value(self, x: np.ndarray) -> float:
        x = _check_x(x, self.n_dims)
        return -float(np.sum((x - self.optimum) ** 2))


@dataclass(frozen=True)
class Rosenbrock(Problem):
    """Rosenbrock on z = 4x - 2 in [-2, 2]^N, negated; optimum 0 at x = 0.75."""

    name = "rosenbrock"

    def value(self, x: np.ndarray) -> float:
        z = 4.0 * _check_x(x, self.n_dims) - 2.0
        return -float(np.sum(100.0 * (z[1:] - z[:-1] ** 2) ** 2 + (1.0 - z[:-1]) ** 2))


@dataclass(frozen=True)
class Rastrigin(Problem):
    """Rastrigin on z = 10.24 (x - c), negated; optimum 0 at c = 0.5 + 0.1 * pattern."""

    name = "rastrigin"

    @property
    def optimum(self) -> np.ndarray:
        return 0.5 + 0.1 * _pattern(self.n_dims, 1.1)

    def value(self, x: np.ndarray) -> float:
        z = 10.24 * (_check_x(x, self.n_dims) - self.optimum)
        return -float(10.0 * self.n_dims + np.sum(z**2 - 10.0 * np.cos(2.0 * np.pi * z)))


@dataclass(frozen=True)
class Plateau(Problem):
    """A Gaussian bump quantised to ``levels`` steps: flat almost everywhere.

    ``floor(levels * exp(-|x - c|^2 / (2 width^2))) / levels``, maximum 1 at c.
    """

    levels: int = 10
    width: float = 0.3

    name = "plateau"

    @property
    def optimum(self) -> np.ndarray:
        return 0.5 + 0.3 * _pattern(self.n_dims, 2.0)

    def value(self, x: np.ndarray) -> float:
        x = _check_x(x, self.n_dims)
        bump = math.exp(-float(np.sum((x - self.optimum) ** 2)) / (2.0 * self.width**2))
        return math.floor(self.levels * bump) / self.levels


@dataclass(frozen=True)
class Cliff(Problem):
    """The fall-cliff analogue of the gait fitness (see the module docstring).

    Attributes:
        noise_sd: Gaussian noise of a walking trial.
        radius: R, radius of the stable ball around ``x_init``.
        edge: width of the fall-probability transition at the ball's edge.
        peak_distance: distance of the speed peak from ``x_init`` (beyond R: the
            fastest gaits fall).
        speed_width: width of the Gaussian speed profile.
        reach_length: how fast the reach of a falling trial shrinks outside R.
    """

    noise_sd: float = 0.05
    radius: float = 0.5
    edge: float = 0.03
    peak_distance: float = 0.75
    speed_width: float = 0.5
    reach_length: float = 0.15

    name = "cliff"

    @property
    def x_init(self) -> np.ndarray:
        return _start_near_centre(self.n_dims)

    @property
    def direction(self) -> np.ndarray:
        return _unit_pattern(self.n_dims, 2.9)

    def _parts(self, x: np.ndarray) -> tuple[float, float, float]:
        """(fall probability, speed in [0, 1], reach in (0, 1]) at x."""
        x = _check_x(x, self.n_dims)
        r = float(np.linalg.norm(x - self.x_init))
        peak = self.x_init + self.peak_distance * self.direction
        speed = math.exp(-float(np.sum((x - peak) ** 2)) / (2.0 * self.speed_width**2))
        z = (r - self.radius) / self.edge
        p_fall = 1.0 / (1.0 + math.exp(-z)) if z > -50 else 0.0
        reach = math.exp(-max(0.0, r - self.radius) / self.reach_length)
        return p_fall, speed, reach

    def value(self, x: np.ndarray) -> float:
        return _expected_trial(*self._parts(x))

    def __call__(self, x: np.ndarray, rng: np.random.Generator) -> float:
        p_fall, speed, reach = self._parts(x)
        if rng.random() < p_fall:
            return speed * reach * float(rng.random())
        return 1.0 + speed + self.noise_sd * float(rng.standard_normal())


def _expected_trial(p_fall: float, speed: float, reach: float) -> float:
    """The expected trial of a cliff problem at a point with these parts: a walk's
    1 + speed, a fall's speed * reach * U(0, 1) (mean half of it)."""
    return (1.0 - p_fall) * (1.0 + speed) + p_fall * speed * reach * 0.5


def _rotation(n: int) -> np.ndarray:
    """A fixed orthogonal matrix (n, n), the same for every run (QR of a pattern)."""
    m = np.stack([_pattern(n, 0.37 * (i + 1)) + (i + 1) * np.eye(n)[i] for i in range(n)])
    q, r = np.linalg.qr(m)
    return q * np.sign(np.diag(r))[None, :]


@dataclass(frozen=True)
class ShapedCliff(Cliff):
    """A cliff problem whose stable region, basins or noise differ from :class:`Cliff`'s.

    Held out from race-cma's design and tuning (which used :class:`Cliff` and the other
    problems above): each changes one thing a real gait may have.

    Attributes:
        axes_ratio: > 1: the stable region is an ellipsoid, rotated by a fixed
            orthogonal matrix, its semi-axes ``radius`` down to ``radius / axes_ratio``
            (geometric); 1: the ball of :class:`Cliff`.
        second_basin: a second stable ball, of radius ``radius`` about
            ``x_init + basin_distance * d2`` (d2 a fixed unit vector), overlapping the
            first where ``basin_distance < 2 radius``: a non-convex stable region
            whose fast gaits lie at the far side of the second ball (the speed peak
            0.25 beyond it), away from the start.
        basin_distance: the distance of the second basin's centre from ``x_init``.
        tail_df: > 0: a walking trial's noise is Student t with this many degrees of
            freedom, scaled by ``noise_sd`` (heavy tails; 2: infinite variance, mean 0,
            so the noise-free value is unchanged); 0: Gaussian.
        skew_shape: > 0: a walking trial's noise is ``noise_sd (k - G) / sqrt(k)``,
            G ~ Gamma(k, 1) with k = ``skew_shape``: mean 0, sd ``noise_sd``, skewness
            ``-2 / sqrt(k)`` (most walks a little above the mean, a few far below it,
            as a gait that now and then stumbles); 0: symmetric noise.
        noise_per_speed: a walking trial's noise sd is ``noise_sd + noise_per_speed *
            speed(x)`` (faster gaits vary more); 0: the same everywhere.
        stumble_rate: the probability that a trial falls wherever it is, even deep
            inside the stable region (a robot that now and then trips):
            p_fall = s + (1 - s) p_edge(x); 0: falls only near and beyond the edge.
        inactive_share: the share of the coordinates (the last floor(share N)) that
            change nothing (parameters of a gait that do not matter); the stable
            region, the speed and its peak live in the others; 0: all matter.
        start_shift: the start vector (and the stable region about it) moved by
            ``-start_shift`` in every coordinate, towards the box's lower walls, so
            that steps reach the walls; 0: near the box's centre.
        speed_levels: > 0: the speed is measured in steps of ``1 / speed_levels``
            (floor), as a coarse timer would: flat terraces with noise on them; 0: the
            exact speed.
        start_offset: the start vector moved this far (box units) from the stable
            region's centre, at right angles to the speed peak's direction, the region
            and the peak staying where they are: at ``radius`` the start gait falls in
            half of its trials (a hand-tuned gait on the edge of what the robot can
            do); 0: the start is the centre.
        sensitivity_ratio: > 1: coordinate i acts ``sensitivity_ratio ** (i / (N - 1))``
            times as strongly as the first (the whole landscape squeezed along the
            later coordinates: parameters whose ranges are not equally sensitive); 1:
            every coordinate alike.
        decoy_height: > 0: a second, lower speed bump of this height (of the main
            peak's 1), width ``decoy_width``, ``decoy_distance`` from the centre at right
            angles to the peak's direction: a local optimum near the start (a change
            of the gait that helps a little and leads away from the best); 0: none.
        decoy_distance, decoy_width: where the decoy lies and how wide it is (box units).
        glitch_rate: the probability that a walking trial reads ``glitch_size`` too
            high (a timer or a distance mis-measured in the gait's favour: rare lucky
            outliers, which a single trial cannot tell from a fast gait); the
            noise-free value, the expected trial, includes them; 0: none.
        glitch_size: how much too high a glitched trial reads.
        stumble_at_peak: > 0: beside ``stumble_rate``, a trial trips wherever it is with
            this probability times the square of its speed (of the peak's 1): the
            faster the gait, the more often it falls, inside the stable region too (a
            fast gait that is also a risky one), so that the best gait in expectation
            is slower than the fastest stable one; 0: stumbles do not depend on the
            speed.
    """

    axes_ratio: float = 1.0
    second_basin: bool = False
    basin_distance: float = 0.45
    tail_df: float = 0.0
    skew_shape: float = 0.0
    noise_per_speed: float = 0.0
    stumble_rate: float = 0.0
    inactive_share: float = 0.0
    start_shift: float = 0.0
    speed_levels: int = 0
    start_offset: float = 0.0
    sensitivity_ratio: float = 1.0
    decoy_height: float = 0.0
    decoy_distance: float = 0.2
    decoy_width: float = 0.15
    glitch_rate: float = 0.0
    glitch_size: float = 0.5
    stumble_at_peak: float = 0.0

    name = "shaped-cliff"

    @property
    def centre(self) -> np.ndarray:
        """The stable region's centre, (N,): the start unless ``start_offset`` moves it."""
        return _start_near_centre(self.n_dims) - self.start_shift

    @property
    def x_init(self) -> np.ndarray:
        if self.start_offset == 0.0:
            return self.centre
        return self.centre + self.start_offset * self.offset_direction

    @property
    def offset_direction(self) -> np.ndarray:
        """The unit vector (N,) along which ``start_offset`` moves the start: at right
        angles to ``direction``."""
        return self._unit_across(5.3)

    @property
    def decoy(self) -> np.ndarray:
        """The decoy bump's centre, (N,): ``decoy_distance`` from the centre, at right
        angles to ``direction``."""
        return self.centre + self.decoy_distance * self._unit_across(6.7)

    @property
    def sensitivities(self) -> np.ndarray:
        """How strongly each coordinate acts, (N,): 1 up to ``sensitivity_ratio``."""
        n = self.n_dims
        if n == 1:
            return np.ones(1)
        return self.sensitivity_ratio ** (np.arange(n) / (n - 1))

    @property
    def active(self) -> np.ndarray:
        """Which coordinates matter, (N,) bool: all but the last floor(share N)."""
        n_off = min(self.n_dims - 1, math.floor(self.inactive_share * self.n_dims))
        return np.arange(self.n_dims) < self.n_dims - n_off

    def _masked_unit(self, phase: float) -> np.ndarray:
        d = _pattern(self.n_dims, phase) * self.active
        return d / np.linalg.norm(d)

    def _unit_across(self, phase: float) -> np.ndarray:
        """A fixed unit vector (N,) of the active coordinates at right angles to
        ``direction``."""
        d = _pattern(self.n_dims, phase) * self.active
        d = d - (d @ self.direction) * self.direction
        return d / np.linalg.norm(d)

    @property
    def direction(self) -> np.ndarray:
        return self._masked_unit(2.9)

    @property
    def basin_direction(self) -> np.ndarray:
        return self._masked_unit(4.1)

    @property
    def peak(self) -> np.ndarray:
        """The speed peak: ``peak_distance`` from the centre along ``direction`` (or
        beyond the second basin's far side); with ``sensitivity_ratio`` in the squeezed
        coordinates of :meth:`_squeezed`."""
        if self.second_basin:
            centre = self.centre + self.basin_distance * self.basin_direction
            return centre + (self.radius + 0.25) * self.basin_direction
        return self.centre + self.peak_distance * self.direction

    def _squeezed(self, x: np.ndarray) -> np.ndarray:
        """``x`` (N,) in the coordinates where the landscape is defined: the centre plus
        the offset from it times :attr:`sensitivities`."""
        if self.sensitivity_ratio == 1.0:
            return x
        return self.centre + (x - self.centre) * self.sensitivities

    def distance(self, x: np.ndarray) -> float:
        """The effective distance from the stable region's centre, in box units (of the
        squeezed coordinates): the region is ``distance < radius``."""
        dx = x - self.centre
        if self.axes_ratio != 1.0:
            n = self.n_dims
            axes = _geometric_axes(self.radius, self.axes_ratio, n)
            return self.radius * float(np.linalg.norm((_rotation(n).T @ dx) / axes))
        r = float(np.linalg.norm(dx))
        if self.second_basin:
            centre = self.centre + self.basin_distance * self.basin_direction
            r = min(r, float(np.linalg.norm(x - centre)))
        return r

    def _parts(self, x: np.ndarray) -> tuple[float, float, float]:
        x = self._squeezed(np.where(self.active, _check_x(x, self.n_dims), self.centre))
        r = self.distance(x)
        speed = math.exp(-float(np.sum((x - self.peak) ** 2)) / (2.0 * self.speed_width**2))
        if self.decoy_height:
            bump = math.exp(-float(np.sum((x - self.decoy) ** 2)) / (2.0 * self.decoy_width**2))
            speed = max(speed, self.decoy_height * bump)
        if self.speed_levels:
            speed = math.floor(self.speed_levels * speed) / self.speed_levels
        z = (r - self.radius) / self.edge
        p_edge = 1.0 / (1.0 + math.exp(-z)) if z > -50 else 0.0
        stumble = self.stumble_rate
        if self.stumble_at_peak:
            stumble = min(1.0, stumble + self.stumble_at_peak * speed * speed)
        p_fall = stumble + (1.0 - stumble) * p_edge
        reach = math.exp(-max(0.0, r - self.radius) / self.reach_length)
        return p_fall, speed, reach

    def __call__(self, x: np.ndarray, rng: np.random.Generator) -> float:
        p_fall, speed, reach = self._parts(x)
        if rng.random() < p_fall:
            return speed * reach * float(rng.random())
        if self.tail_df > 0:
            noise = float(rng.standard_t(self.tail_df))
        elif self.skew_shape > 0:
            k = self.skew_shape
            noise = (k - float(rng.gamma(k))) / math.sqrt(k)
        else:
            noise = float(rng.standard_normal())
        sd = self.noise_sd + self.noise_per_speed * speed
        walk = 1.0 + speed + sd * noise
        if self.glitch_rate and rng.random() < self.glitch_rate:
            walk += self.glitch_size
        return walk

    def value(self, x: np.ndarray) -> float:
        p_fall, speed, reach = self._parts(x)
        v = _expected_trial(p_fall, speed, reach)
        if self.glitch_rate:
            v += (1.0 - p_fall) * self.glitch_rate * self.glitch_size
        return v


@dataclass(frozen=True)
class Ridge(Problem):
    """A smooth, fall-free, ill-conditioned bump: ``1.25 + exp(-q(x) / 2)``.

    ``q(x) = sum_i ((Q^T (x - c))_i / a_i)^2`` with Q a fixed rotation and semi-axes
    a_i from ``axis_long`` down to ``axis_long / axes_ratio`` (geometric); the centre
    c lies ``centre_distance`` from ``x_init`` along a fixed unit direction. No trial
    falls (a value below 1 would take Gaussian noise of 5 sd), so a fall model has
    nothing to model. Maximum 2.25 at c.
    """

    noise_sd: float = 0.05
    axis_long: float = 0.5
    axes_ratio: float = 5.0
    centre_distance: float = 0.3

    name = "ridge"

    @property
    def x_init(self) -> np.ndarray:
        return _start_near_centre(self.n_dims)

    @property
    def optimum(self) -> np.ndarray:
        d = _pattern(self.n_dims, 5.3)
        return self.x_init + self.centre_distance * d / np.linalg.norm(d)

    def value(self, x: np.ndarray) -> float:
        x = _check_x(x, self.n_dims)
        n = self.n_dims
        axes = _geometric_axes(self.axis_long, self.axes_ratio, n)
        u = (_rotation(n).T @ (x - self.optimum)) / axes
        return 1.25 + math.exp(-0.5 * float(u @ u))


HELD_OUT: dict[str, dict[str, object]] = {
    "cliff-ellipse": {"axes_ratio": 4.0, "radius": 0.35},
    "cliff-two-basins": {"second_basin": True, "radius": 0.3},
    "cliff-heavy-tail": {"tail_df": 2.0, "noise_sd": 0.1},
}
"""The held-out suite (:class:`ShapedCliff`'s settings by name): problems added after
race-cma's design, never used to tune it; docs/optimizers-measured.md, "On problems it
was not tuned on"."""

_NEAR = {"radius": 0.2, "peak_distance": 0.3, "speed_width": 0.25}
"""cliff-near's geometry: a small stable region, the fast gaits near the start."""
_FAR = {"radius": 0.8, "peak_distance": 1.1, "speed_width": 0.6}
"""cliff-far's geometry: a large stable region, the fast gaits far from the start."""

SECOND_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-skewed": (ShapedCliff, {"skew_shape": 0.25, "noise_sd": 0.1}),
    "cliff-speed-noise": (ShapedCliff, {"noise_sd": 0.02, "noise_per_speed": 0.1}),
    "cliff-near": (ShapedCliff, {**_NEAR}),
    "ridge-noisy": (Ridge, {}),
}
"""The second held-out suite, (class, settings) by name: added, with the test it is
read by, after race-cma's successor was designed on the first held-out suite and
before the successor was run on these; docs/optimizers-measured.md, "A second held-out
suite". Skewed walking noise (its median is not its mean), noise that grows with the
speed, a small stable region with the fast gaits near the start (where large steps
cost), and a smooth problem without falls."""

THIRD_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-stumbles": (ShapedCliff, {"stumble_rate": 0.15}),
    "cliff-far": (ShapedCliff, {**_FAR}),
    "cliff-few-active": (ShapedCliff, {"inactive_share": 0.5}),
    "ridge-loud": (Ridge, {"noise_sd": 0.1}),
}
"""The third held-out suite, (class, settings) by name: added, with the test it is read
by, after the second suite had been seen and before any method changed after it was run
on these; docs/optimizers-measured.md, "A third held-out suite". Falls anywhere (15 %
of trials trip, even at the start), a large stable region with the fast gaits far from
the start (where small steps cost), half of the coordinates doing nothing, and the
smooth ridge with twice the noise."""

FOURTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-narrow": (ShapedCliff, {"peak_distance": 0.5, "speed_width": 0.25}),
    "cliff-soft-edge": (ShapedCliff, {"edge": 0.08}),
    "cliff-wall": (ShapedCliff, {"start_shift": 0.32}),
    "cliff-steps": (ShapedCliff, {"speed_levels": 8}),
}
"""The fourth held-out suite, (class, settings) by name: added, with the test it is read
by, after the third suite had been seen and before any method changed after it was run
on these; docs/optimizers-measured.md, "A fourth held-out suite". A narrow speed peak
at the stable edge, an edge across which falls grow slowly (speed traded against
falls), a start near the box's walls, and a speed measured in coarse steps (flat
terraces)."""

FIFTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-loud": (ShapedCliff, {"noise_sd": 0.15}),
    "cliff-start-edge": (ShapedCliff, {"start_offset": 0.48}),
    "cliff-scaled": (ShapedCliff, {"sensitivity_ratio": 4.0}),
    "cliff-inner-peak": (ShapedCliff, {"peak_distance": 0.3, "speed_width": 0.3}),
}
"""The fifth held-out suite, (class, settings) by name: added, with the test it is read
by, after the fourth suite had been seen and a successor of race-cma2 designed on the
first four, before that successor was run on these; docs/optimizers-measured.md, "A
fifth held-out suite". The cliff with three times the walking noise, a start on the
stable edge (the start gait falls in a third of its trials), coordinates four times as
sensitive at one end as at the other, and the fastest gait well inside the stable
region (nothing to gain at the edge)."""

SIXTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-decoy": (ShapedCliff, {"decoy_height": 0.65}),
    "cliff-far-stumbles": (
        ShapedCliff,
        {"stumble_rate": 0.1, **_FAR},
    ),
    "cliff-scaled-soft": (ShapedCliff, {"sensitivity_ratio": 3.0, "edge": 0.08}),
    "cliff-edge-loud": (ShapedCliff, {"start_offset": 0.45, "noise_sd": 0.1}),
}
"""The sixth held-out suite, (class, settings) by name: added, with the test it is read
by, after the fifth suite had been read and before race-cma3 (fixed before the fifth)
or any later method was run on these; docs/optimizers-measured.md, "A sixth held-out
suite". A lower speed bump near the start, away from the best gaits (a local
optimum), and three problems with two of the earlier suites' difficulties at once, as
a real robot has them: random stumbles on the way to a far optimum, unequal
sensitivities with a soft edge, a start on the edge with twice the noise."""

SEVENTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-glitches": (ShapedCliff, {"glitch_rate": 0.05}),
    "cliff-far-loud": (
        ShapedCliff,
        {**_FAR, "noise_sd": 0.1},
    ),
    "cliff-ellipse-stumbles": (
        ShapedCliff,
        {"axes_ratio": 4.0, "radius": 0.35, "stumble_rate": 0.1},
    ),
    "cliff-basins-loud": (ShapedCliff, {"second_basin": True, "radius": 0.3, "noise_sd": 0.1}),
}
"""The seventh held-out suite, (class, settings) by name: added, with the test it is
read by, after the sixth suite had been read and before any method designed after it
was run on these; docs/optimizers-measured.md, "A seventh held-out suite". Rare lucky
outliers (one walk in twenty reads 0.5 too high), and three problems with two earlier
difficulties at once: twice the noise on the way to a far optimum, stumbles in a long
thin stable region, twice the noise in the two-basin region."""

EIGHTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-basins-neck": (
        ShapedCliff,
        {"second_basin": True, "radius": 0.3, "basin_distance": 0.55},
    ),
    "ridge-far": (Ridge, {"centre_distance": 0.35}),
    "cliff-near-stumbles": (
        ShapedCliff,
        {**_NEAR, "stumble_rate": 0.1},
    ),
    "cliff-glitches-stumbles": (ShapedCliff, {"glitch_rate": 0.05, "stumble_rate": 0.1}),
}
"""The eighth held-out suite, (class, settings) by name: added, with the test it is read
by, after the seventh suite had been read and before any method designed after it was
run on these; docs/optimizers-measured.md, "An eighth held-out suite". Two stable
regions joined by a narrow neck (the way to the fast gaits passes through falls), the
smooth ridge with its top further from the start, and two problems with two earlier
difficulties at once: stumbles where the fast gaits lie near the start in a small
stable region, stumbles with lucky outliers."""

NINTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-soft-stumbles": (ShapedCliff, {"edge": 0.08, "stumble_rate": 0.1}),
    "cliff-narrow-loud": (
        ShapedCliff,
        {"peak_distance": 0.5, "speed_width": 0.25, "noise_sd": 0.1},
    ),
    "cliff-wall-skewed": (
        ShapedCliff,
        {"start_shift": 0.32, "skew_shape": 0.25, "noise_sd": 0.1},
    ),
    "cliff-decoy-far": (
        ShapedCliff,
        {"decoy_height": 0.65, **_FAR},
    ),
}
"""The ninth held-out suite, (class, settings) by name: added, with the test it is read
by, after the eighth suite had been read and a successor of race-cma3 designed on the
first four, before that successor was run on these; docs/optimizers-measured.md, "A
ninth held-out suite". Four problems with two earlier difficulties at once: stumbles
across a soft edge, twice the noise at a narrow peak on the edge, skewed noise with
the start near the box's walls, a lower speed bump near the start on the way to a far
optimum."""

TENTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-risky-speed": (ShapedCliff, {"stumble_at_peak": 0.5}),
    "cliff-far-tail": (
        ShapedCliff,
        {**_FAR, "tail_df": 2.0, "noise_sd": 0.1},
    ),
    "cliff-scaled-stumbles": (ShapedCliff, {"sensitivity_ratio": 4.0, "stumble_rate": 0.1}),
    "cliff-edge-stumbles": (ShapedCliff, {"start_offset": 0.48, "stumble_rate": 0.1}),
}
"""The tenth held-out suite, (class, settings) by name: added, with the test it is read
by, after the ninth suite had been read and before any method was run on these;
docs/optimizers-measured.md, "A tenth held-out suite". Falls that grow with the speed
everywhere (the best gait in expectation is slower than the fastest stable one), and
three problems with two earlier difficulties at once: heavy-tailed noise on the way
to a far optimum, stumbles with coordinates of unequal sensitivity, stumbles with the
start on the stable edge."""

ELEVENTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-far-offset": (
        ShapedCliff,
        {**_FAR, "start_offset": 0.6},
    ),
    "cliff-far-speed-noise": (
        ShapedCliff,
        {**_FAR, "noise_sd": 0.02, "noise_per_speed": 0.1},
    ),
    "cliff-near-tail": (
        ShapedCliff,
        {**_NEAR, "tail_df": 2.0, "noise_sd": 0.1},
    ),
    "ridge-far-loud": (Ridge, {"centre_distance": 0.35, "noise_sd": 0.1}),
}
"""The eleventh held-out suite, (class, settings) by name: added, with the test it is
read by, after the tenth suite had been read and a successor of race-cma4 designed on
the first four, before that successor was run on these; docs/optimizers-measured.md,
"An eleventh held-out suite". Four problems with two earlier difficulties at once: a
far optimum with the start moved sideways towards the stable edge (wide steps fall on
one side, the gain lies far along another), a far optimum under noise that grows with
the speed, heavy-tailed noise at a small stable region near the start, and the far
smooth ridge with twice the noise."""

TWELFTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-far-skewed": (ShapedCliff, {**_FAR, "skew_shape": 0.25, "noise_sd": 0.1}),
    "cliff-far-scaled": (ShapedCliff, {**_FAR, "sensitivity_ratio": 4.0}),
    "cliff-near-loud": (
        ShapedCliff,
        {**_NEAR, "noise_sd": 0.15},
    ),
    "cliff-far-risky": (ShapedCliff, {**_FAR, "stumble_at_peak": 0.5}),
}
"""The twelfth held-out suite, (class, settings) by name: added, with the test it is
read by, after the eleventh suite had been read, before any method was run on these
and with no method changed since; docs/optimizers-measured.md, "A twelfth held-out
suite". Four problems with two earlier difficulties at once: skewed noise on the way
to a far optimum, coordinates of unequal sensitivity on the way to a far optimum,
three times the noise at a small stable region near the start, and trips that grow
with the speed on the way to a far optimum."""

THIRTEENTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-far-ellipse": (ShapedCliff, {**_FAR, "axes_ratio": 4.0}),
    "cliff-wall-stumbles": (ShapedCliff, {"start_shift": 0.32, "stumble_rate": 0.1}),
    "cliff-decoy-loud": (ShapedCliff, {"decoy_height": 0.65, "noise_sd": 0.1}),
    "cliff-far-few-active": (ShapedCliff, {**_FAR, "inactive_share": 0.5}),
}
"""The thirteenth held-out suite, (class, settings) by name: added, with the test it is
read by, after the twelfth suite had been read, before any method was run on these
and with no method changed since; docs/optimizers-measured.md, "A thirteenth held-out
suite". Four problems with two earlier difficulties at once: the far geometry in a
long thin stable region (the best gaits lie at its edge, nearer the start than the far
optimum), stumbles with the start near the box's walls, twice the noise with a lower
speed bump near the start, and half of the coordinates doing nothing on the way to a
far optimum."""

FOURTEENTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-wall-far": (ShapedCliff, {**_FAR, "start_shift": 0.32}),
    "cliff-wall-loud": (ShapedCliff, {"start_shift": 0.32, "noise_sd": 0.15}),
    "cliff-near-skewed": (ShapedCliff, {**_NEAR, "skew_shape": 0.25, "noise_sd": 0.1}),
    "cliff-few-active-stumbles": (ShapedCliff, {"inactive_share": 0.5, "stumble_rate": 0.1}),
}
"""The fourteenth held-out suite, (class, settings) by name: added, with the test it is
read by, after the thirteenth suite had been read and a successor of race-cma5 designed
on the first four, before that successor was run on these; docs/optimizers-measured.md,
"A fourteenth held-out suite". Four problems with two earlier difficulties at once: the
far geometry with the start near the box's walls (the speed peak lies beyond them),
three times the noise with the start near the walls, skewed noise at a small stable
region near the start, and stumbles with half of the coordinates doing nothing."""

FIFTEENTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-far-glitches": (ShapedCliff, {**_FAR, "glitch_rate": 0.05}),
    "cliff-speed-noise-stumbles": (
        ShapedCliff,
        {"noise_sd": 0.02, "noise_per_speed": 0.1, "stumble_rate": 0.1},
    ),
    "cliff-loud-tail": (ShapedCliff, {"tail_df": 2.0, "noise_sd": 0.15}),
    "cliff-decoy-stumbles": (ShapedCliff, {"decoy_height": 0.65, "stumble_rate": 0.1}),
}
"""The fifteenth held-out suite, (class, settings) by name: added, with the test it is
read by, after the fourteenth suite had been read and with no method changed since,
before any method was run on these; docs/optimizers-measured.md, "A fifteenth held-out
suite". Four problems with two earlier difficulties at once, away from the box's walls
(where race-cma6 walks race-cma5's trials): rare lucky outliers on the way to a far
optimum, noise that grows with the speed with stumbles, heavy-tailed noise at three times
the cliff's level, and stumbles with a lower speed bump near the start."""

SIXTEENTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-narrow-stumbles": (
        ShapedCliff,
        {"peak_distance": 0.5, "speed_width": 0.25, "stumble_rate": 0.1},
    ),
    "cliff-glitches-loud": (ShapedCliff, {"glitch_rate": 0.05, "noise_sd": 0.15}),
    "cliff-inner-tail": (
        ShapedCliff,
        {"peak_distance": 0.3, "speed_width": 0.3, "tail_df": 2.0, "noise_sd": 0.1},
    ),
    "cliff-far-soft-edge": (ShapedCliff, {**_FAR, "edge": 0.08}),
}
"""The sixteenth held-out suite, (class, settings) by name: added, with the test it is
read by, after the fifteenth suite had been read and before any method designed after it
was run on these; docs/optimizers-measured.md, "A sixteenth held-out suite". Four
problems with two earlier difficulties at once, three of them where the choice among
gaits found near the best ones decides (where a shorter race would cost): stumbles at a
narrow speed peak on the stable edge, rare lucky outliers under three times the noise,
heavy-tailed noise with the fastest gait well inside the stable region; and an edge
across which falls grow slowly on the way to a far optimum."""

SEVENTEENTH_HELD_OUT: dict[str, tuple[type[Problem], dict[str, object]]] = {
    "cliff-far-louder": (ShapedCliff, {**_FAR, "noise_sd": 0.15}),
    "cliff-skewed-stumbles": (
        ShapedCliff,
        {"skew_shape": 0.25, "noise_sd": 0.1, "stumble_rate": 0.1},
    ),
    "cliff-speed-noise-glitches": (
        ShapedCliff,
        {"noise_sd": 0.02, "noise_per_speed": 0.1, "glitch_rate": 0.05},
    ),
    "cliff-stumbles-loud": (ShapedCliff, {"stumble_rate": 0.15, "noise_sd": 0.1}),
}
"""The seventeenth held-out suite, (class, settings) by name: added, with the test it is
read by, after the sixteenth suite had been read and with no method changed since,
before any method was run on these; docs/optimizers-measured.md, "A seventeenth held-out
suite". Four problems with two earlier difficulties at once, of the kind where race-cma
has trailed TBPSA at 200 trials (noise on the way to better gaits, which race-cma7's
shorter race was designed for and its first blind read did not hold): three times the
noise on the way to a far optimum, skewed noise with stumbles, noise that grows with the
speed with rare lucky outliers, and the cliff's stumbles under twice the noise."""

LATER_HELD_OUT: tuple[dict[str, tuple[type[Problem], dict[str, object]]], ...] = (
    SECOND_HELD_OUT,
    THIRD_HELD_OUT,
    FOURTH_HELD_OUT,
    FIFTH_HELD_OUT,
    SIXTH_HELD_OUT,
    SEVENTH_HELD_OUT,
    EIGHTH_HELD_OUT,
    NINTH_HELD_OUT,
    TENTH_HELD_OUT,
    ELEVENTH_HELD_OUT,
    TWELFTH_HELD_OUT,
    THIRTEENTH_HELD_OUT,
    FOURTEENTH_HELD_OUT,
    FIFTEENTH_HELD_OUT,
    SIXTEENTH_HELD_OUT,
    SEVENTEENTH_HELD_OUT,
)
"""The held-out suites after the first, in the order they were added."""


def held_out_names() -> list[str]:
    """The problems of every held-out suite, in order (the bench runs them only when
    named)."""
    return [*HELD_OUT, *(name for suite in LATER_HELD_OUT for name in suite)]


#: name -> (class, noise_sd); noise levels are about a tenth of the value range
#: near the start vector.
_PROBLEMS: dict[str, tuple[type[Problem], float | None]] = {
    "cliff": (Cliff, None),
    "plateau": (Plateau, 0.05),
    "sphere": (Sphere, 0.0),
    "sphere-noisy": (Sphere, 0.05),
    "rosenbrock": (Rosenbrock, 0.0),
    "rosenbrock-noisy": (Rosenbrock, 1.0),
    "rastrigin": (Rastrigin, 0.0),
    "rastrigin-noisy": (Rastrigin, 5.0),
}


def problem_names() -> list[str]:
    """The names :func:`make_problem` knows (the held-out suites last, in order)."""
    return [*_PROBLEMS, *held_out_names()]


def parse_problem_at(text: str, min_dims: int = 1) -> tuple[str, int]:
    """``NAME:N`` (a bench script's problem at a dimension) -> (NAME, N). Raises
    ValueError naming what is wrong: an unknown NAME, or N not a whole number >=
    ``min_dims``."""
    name, _, dim = text.partition(":")
    if name not in problem_names():
        near = closest(name, problem_names())
        raise ValueError(
            f"unknown problem {name!r}" + (f" (did you mean {near!r}?)" if near else "")
        )
    if not dim.isdigit() or int(dim) < min_dims:
        raise ValueError(f"{text!r}: give NAME:N with N >= {min_dims}")
    return name, int(dim)


def make_problem(name: str, n_dims: int) -> Problem:
    """The synthetic problem ``name`` in ``n_dims`` dimensions. Unknown name -> ValueError."""
    if name in HELD_OUT:
        return ShapedCliff(n_dims, **HELD_OUT[name])  # type: ignore[arg-type]
    for suite in LATER_HELD_OUT:
        if name in suite:
            cls2, settings = suite[name]
            return cls2(n_dims, **settings)  # type: ignore[arg-type]
    if name not in _PROBLEMS:
        raise ValueError(unknown_name("problem", name, problem_names()))
    cls, noise_sd = _PROBLEMS[name]
    if noise_sd is None:
        return cls(n_dims)
    return cls(n_dims, noise_sd=noise_sd)
