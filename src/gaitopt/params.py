"""Table I: the 13 optimised gait parameters, their ranges, defaults and sets.

Two more, beyond the paper (``extension``): the gains of the step adjustment, a
feedback beyond Sec. V (:mod:`gaitopt.gait.feedback`); 0 by default, so the
hand-tuned gait and every gait of Table I's 13 walk as before. A gait's dict
(:meth:`GaitParams.as_dict`) lists them only where they are set, so that every gait
stored before they existed is the same dict.

Every parameter has a physical range, unit and hand-tuned default. Optimisers see
only the parameters of a :class:`ParameterSet`, each mapped linearly from its
range to [0, 1]. Ranges follow Table II where it fits our simulated robot and are
our own choice (documented per entry and in ``docs/robot.md``) where it does not.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from gaitopt.names import unknown as unknown_name


@dataclass(frozen=True)
class Parameter:
    """One row of Table I.

    Attributes:
        name: identifier used everywhere (CLI ``--set NAME=VALUE``, configs, storage).
        symbol: the paper's symbol.
        unit: physical unit of ``low``, ``high`` and ``default``.
        low, high: the range searched by the optimisers.
        default: the hand-tuned value.
        real_robot: starred in Table I (optimised on the real robot, Sec. IX).
        description: what it does.
        extension: not in Table I: gaitopt's own, 0 (off) by default.
    """

    name: str
    symbol: str
    unit: str
    low: float
    high: float
    default: float
    real_robot: bool
    description: str
    extension: bool = False

    def to_unit(self, value: float) -> float:
        """Physical value -> [0, 1]."""
        return (value - self.low) / (self.high - self.low)

    def to_physical(self, u: float) -> float:
        """[0, 1] -> physical value."""
        return self.low + u * (self.high - self.low)


PI = math.pi

PARAMETERS: tuple[Parameter, ...] = (
    # Table II: 0.66-0.93 Hz on Jupp. Our model's good gaits step at 1.5-2.0 Hz
    # (full cycles); below 1.2 Hz it rocks over and falls sideways.
    Parameter(
        "psi",
        "ψ",
        "Hz",
        1.2,
        2.4,
        1.6,
        True,
        "step frequency: full gait cycles (two steps) per second",
    ),
    # Table II gives [1.0, 3.0] in an unstated engine unit; ours is the leg pitch
    # amplitude. Above 0.25 rad the 13 cm legs stumble at any frequency we tried.
    Parameter(
        "a_swing",
        "a_Swing",
        "rad",
        0.0,
        0.25,
        0.10,
        True,
        "amplitude of the leg swing in walking direction (leg pitch)",
    ),
    # Table II: [0.075, 0.175] (its initial value 0.013 is a typo); ours is the leg
    # roll amplitude, scaled to our narrower hips.
    Parameter(
        "a_shift",
        "a_Shift",
        "rad",
        0.02,
        0.10,
        0.06,
        True,
        "amplitude of the lateral weight shift (leg roll)",
    ),
    Parameter(
        "lambda_footswing",
        "λ_FootSwing",
        "1",
        0.0,
        0.5,
        0.3,
        True,
        "fraction of the leg swing followed by the foot pitch (Table II: [0.15, 0.35])",
    ),
    Parameter(
        "lambda_footpitch",
        "λ_FootPitch",
        "rad",
        -0.03,
        0.08,
        0.03,
        True,
        "constant foot pitch: forward tilt of the whole robot (Table II: [0.02, 0.08])",
    ),
    Parameter(
        "a_footpitch",
        "a_FootPitch",
        "rad",
        0.0,
        0.05,
        0.02,
        True,
        "amplitude of the foot pitch oscillation once per step (Table II: [0, 0.02])",
    ),
    Parameter(
        "rho_footpitch",
        "ρ_FootPitch",
        "rad",
        -PI,
        PI,
        0.0,
        False,
        "phase shift of the a_FootPitch oscillation",
    ),
    Parameter(
        "lambda_legspread",
        "λ_LegSpread",
        "rad",
        -0.02,
        0.08,
        0.04,
        False,
        "offset of the lateral leg angle (spreads the legs)",
    ),
    Parameter(
        "a_arms",
        "a_Arms",
        "rad",
        0.0,
        0.5,
        0.2,
        False,
        "amplitude of the arm swing (shoulder pitch)",
    ),
    # Table II: K^r in [0.4, 1.0], K^p in [0, 0.5] in unstated units. Ours are
    # foot rad per trunk rad/s; K^p above about 0.1 s makes the standing robot
    # oscillate in pitch and fall (servo lag in the loop), so its range stops there.
    Parameter(
        "k_r",
        "K^r",
        "s",
        0.0,
        0.4,
        0.15,
        True,
        "gyro P-gain, roll: foot roll (rad) per trunk roll rate (rad/s)",
    ),
    Parameter(
        "k_p",
        "K^p",
        "s",
        0.0,
        0.1,
        0.03,
        True,
        "gyro P-gain, pitch: foot pitch (rad) per trunk pitch rate (rad/s)",
    ),
    Parameter(
        "phi_reset",
        "Φ_Reset",
        "rad",
        -0.35 * PI,
        0.35 * PI,
        -0.2,
        True,
        "leg phase set at a heel strike (phase reset); Table II's range",
    ),
    Parameter(
        "t_trans",
        "T_Trans",
        "s",
        0.02,
        0.3,
        0.15,
        False,
        "transition time over which a phase reset is faded in",
    ),
    # Beyond Sec. V: the step adjustment (gaitopt.gait.feedback.StepAdjustment). A
    # stumble tips the trunk at about 0.5 rad/s; 0.3 s then moves the swing foot by
    # 0.15 rad of leg angle, about the hand-tuned swing's amplitude.
    Parameter(
        "k_step_p",
        "K_Step^p",
        "s",
        0.0,
        0.3,
        0.0,
        False,
        "step adjustment, sagittal: swing leg forwards (rad) per filtered trunk pitch "
        "rate forwards (rad/s); not in Table I",
        extension=True,
    ),
    Parameter(
        "k_step_r",
        "K_Step^r",
        "s",
        0.0,
        0.2,
        0.0,
        False,
        "step adjustment, lateral: swing leg outwards (rad) per filtered trunk roll rate "
        "towards it (rad/s); not in Table I",
        extension=True,
    ),
)

TABLE_I: tuple[Parameter, ...] = tuple(p for p in PARAMETERS if not p.extension)
"""The paper's 13."""

PARAMETER_BY_NAME: dict[str, Parameter] = {p.name: p for p in PARAMETERS}


def _key(name: str) -> str:
    return name.strip().lower().replace("^", "_").replace("-", "_")


_ALIASES: dict[str, str] = {_key(p.name): p.name for p in PARAMETERS}
_ALIASES.update({_key(p.symbol): p.name for p in PARAMETERS if p.symbol.isascii()})


def lookup(name: str) -> Parameter:
    """The parameter called ``name`` (case-insensitive; ``K^r`` and ``a_Swing`` work too).

    Raises:
        KeyError: with the list of known names, if there is none such.
    """
    canonical = _ALIASES.get(_key(name))
    if canonical is None:
        raise KeyError(unknown_name("parameter", name, (p.name for p in PARAMETERS)))
    return PARAMETER_BY_NAME[canonical]


@dataclass(frozen=True)
class GaitParams:
    """All 13 parameters of Table I in physical units, and the step adjustment's two
    gains (0: off; see :data:`PARAMETERS`)."""

    psi: float
    a_swing: float
    a_shift: float
    lambda_footswing: float
    lambda_footpitch: float
    a_footpitch: float
    rho_footpitch: float
    lambda_legspread: float
    a_arms: float
    k_r: float
    k_p: float
    phi_reset: float
    t_trans: float
    k_step_p: float = 0.0
    k_step_r: float = 0.0

    def as_dict(self) -> dict[str, float]:
        """Every parameter of Table I by name, in its order, then the gains beyond it
        that are set (not 0): a gait of Table I's 13 is the dict it always was.
        (``dataclasses.asdict`` without its deep copy: it is called for every stored
        trial.)"""
        out = {name: getattr(self, name) for name in _TABLE_I_NAMES}
        for name in _EXTENSION_NAMES:
            value = getattr(self, name)
            if value != 0.0:
                out[name] = value
        return out

    def replace(self, **changes: float) -> GaitParams:
        return dataclasses.replace(self, **changes)

    def validate(self, parameters: tuple[Parameter, ...] | None = None) -> None:
        """Raise ``ValueError`` if any value is NaN, infinite or out of its range
        (``parameters``: the ranges, a robot's :func:`scaled_parameters`; default
        Table I's)."""
        for p in parameters or PARAMETERS:
            check_value(p, getattr(self, p.name))


def check_value(param: Parameter, value: float) -> None:
    """Raise ``ValueError`` unless ``value`` is finite and inside ``param``'s range."""
    if not math.isfinite(value):
        raise ValueError(f"{param.name} must be a finite number, got {value!r}")
    if not param.low <= value <= param.high:
        raise ValueError(
            f"{param.name} = {value:g} is outside its range "
            f"[{param.low:g}, {param.high:g}] {param.unit}"
        )


def parse_assignments(
    items: Sequence[str], parameters: Sequence[Parameter] | None = None
) -> dict[str, float]:
    """``--set`` values, ``["psi=1.8", "K^r=0.1"]`` -> ``{"psi": 1.8, "k_r": 0.1}``
    (names as in ``gaitopt params``, the paper's spellings too), each checked against
    its range in ``parameters`` (a robot's scaled table; default Table I's). Raises
    ValueError naming the item: not NAME=VALUE, an unknown name, not a number, out of
    range, a parameter given twice."""
    table = {p.name: p for p in parameters or PARAMETERS}
    values: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--set expects NAME=VALUE, got {item!r}")
        try:
            param = table[lookup(name).name]
        except KeyError as err:
            raise ValueError(err.args[0]) from None
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"--set {param.name}: {text!r} is not a number") from None
        check_value(param, value)
        if param.name in values:
            raise ValueError(
                f"--set {param.name} given twice ({values[param.name]:g} and {value:g}); "
                "give each parameter once"
            )
        values[param.name] = value
    return values


_TABLE_I_NAMES = tuple(p.name for p in TABLE_I)
_EXTENSION_NAMES = tuple(p.name for p in PARAMETERS if p.extension)

DEFAULTS = GaitParams(**{p.name: p.default for p in PARAMETERS})
"""The hand-tuned gait."""


REFERENCE_LEG_LENGTH_M = 0.26
"""Jupp's leg (hip axes to ankle axes), the robot Table I's ranges are for."""
REFERENCE_HIP_HALF_WIDTH_M = 0.045
"""Half the distance between Jupp's hips."""

TIME_EXPONENTS: dict[str, int] = {
    "psi": -1,
    "k_r": 1,
    "k_p": 1,
    "t_trans": 1,
    "k_step_p": 1,
    "k_step_r": 1,
}
"""The parameters whose unit holds time, and its power: their ranges and defaults
scale with the robot's time scale (``psi`` inversely)."""

LATERAL_PARAMETERS = ("a_shift", "lambda_legspread")
"""The leg roll angles that carry the weight over a foot: they scale with the hips'
width over the leg's length."""


@dataclass(frozen=True)
class GaitScale:
    """How a robot's gait ranges differ from Jupp's (Table I's).

    Attributes:
        time: ``sqrt(leg_length / 0.26 m)``: a pendulum of the robot's leg swings this
            many times slower than Jupp's (equal Froude number), so the step frequency
            is divided by it and the gains and times in seconds multiplied.
        lateral: ``(hip_half_width / leg_length) / (0.045 m / 0.26 m)``: the leg roll
            that moves the trunk over a foot, relative to Jupp's.
    """

    time: float = 1.0
    lateral: float = 1.0

    @property
    def is_reference(self) -> bool:
        return self.time == 1.0 and self.lateral == 1.0


def scale_for(leg_length_m: float, hip_half_width_m: float) -> GaitScale:
    """The scale of a robot with legs ``leg_length_m`` long and hips
    ``2 * hip_half_width_m`` apart (Jupp: exactly 1, 1)."""
    if leg_length_m == REFERENCE_LEG_LENGTH_M and hip_half_width_m == REFERENCE_HIP_HALF_WIDTH_M:
        return GaitScale()
    time = math.sqrt(leg_length_m / REFERENCE_LEG_LENGTH_M)
    lateral = (hip_half_width_m / leg_length_m) / (
        REFERENCE_HIP_HALF_WIDTH_M / REFERENCE_LEG_LENGTH_M
    )
    return GaitScale(round(time, 6), round(lateral, 6))


def _scaled(p: Parameter, scale: GaitScale) -> Parameter:
    factor = 1.0
    if p.name in TIME_EXPONENTS:
        factor = scale.time ** TIME_EXPONENTS[p.name]
    elif p.name in LATERAL_PARAMETERS:
        factor = scale.lateral
    if factor == 1.0:
        return p
    return dataclasses.replace(
        p, low=p.low * factor, high=p.high * factor, default=p.default * factor
    )


_SCALED: dict[GaitScale, tuple[Parameter, ...]] = {}


def scaled_parameters(scale: GaitScale | None = None) -> tuple[Parameter, ...]:
    """Every parameter with its range and default for a robot of ``scale`` (None or
    Jupp's: :data:`PARAMETERS` itself). Only those of :data:`TIME_EXPONENTS` and
    :data:`LATERAL_PARAMETERS` change; angles and fractions are the same on any robot."""
    if scale is None or scale.is_reference:
        return PARAMETERS
    table = _SCALED.get(scale)
    if table is None:
        table = _SCALED[scale] = tuple(_scaled(p, scale) for p in PARAMETERS)
    return table


def _scaled_by_name(scale: GaitScale) -> dict[str, Parameter]:
    return {p.name: p for p in scaled_parameters(scale)}


def scaled_defaults(scale: GaitScale | None = None) -> GaitParams:
    """The hand-tuned gait scaled to a robot (:data:`DEFAULTS` for Jupp)."""
    if scale is None or scale.is_reference:
        return DEFAULTS
    return GaitParams(**{p.name: p.default for p in scaled_parameters(scale)})


def with_overrides(
    base: GaitParams,
    overrides: Mapping[str, float],
    parameters: tuple[Parameter, ...] | None = None,
) -> GaitParams:
    """``base`` with some values replaced by name, each checked against its range
    (in ``parameters``, a robot's :func:`scaled_parameters`; default Table I's)."""
    table = {p.name: p for p in parameters or PARAMETERS}
    changes: dict[str, float] = {}
    for name, value in overrides.items():
        param = table[lookup(name).name]
        check_value(param, float(value))
        changes[param.name] = float(value)
    return base.replace(**changes)


@dataclass(frozen=True)
class ParameterSet:
    """The parameters an optimiser searches, in a fixed order.

    Parameters not in the set keep the values of a base :class:`GaitParams`.
    """

    name: str
    names: tuple[str, ...]
    scale: GaitScale | None = None
    """The robot's scale of the ranges (None: Table I's, Jupp's)."""

    def __post_init__(self) -> None:
        for n in self.names:
            if n not in PARAMETER_BY_NAME:
                raise KeyError(f"parameter set {self.name!r}: unknown parameter {n!r}")
        if len(set(self.names)) != len(self.names):
            raise ValueError(f"parameter set {self.name!r} names a parameter twice")

    @property
    def n_dims(self) -> int:
        return len(self.names)

    @property
    def parameters(self) -> tuple[Parameter, ...]:
        table = PARAMETER_BY_NAME if self.scale is None else _scaled_by_name(self.scale)
        return tuple(table[n] for n in self.names)

    def to_physical(self, x: Iterable[float], base: GaitParams = DEFAULTS) -> GaitParams:
        """Unit vector, shape (n_dims,), in [0, 1] -> full physical parameters.

        Raises:
            ValueError: wrong shape, NaN, or an entry outside [0, 1].
        """
        u = np.asarray(list(x), dtype=float)
        if u.shape != (self.n_dims,):
            raise ValueError(f"expected {self.n_dims} values for set {self.name!r}, got {u.shape}")
        if not np.all(np.isfinite(u)):
            raise ValueError(f"parameter vector contains NaN or infinity: {u.tolist()}")
        if np.any(u < 0.0) or np.any(u > 1.0):
            raise ValueError(f"normalised parameters must lie in [0, 1], got {u.tolist()}")
        changes = {
            p.name: p.to_physical(float(ui)) for p, ui in zip(self.parameters, u, strict=True)
        }
        return base.replace(**changes)

    def to_unit(self, params: GaitParams) -> np.ndarray:
        """Full physical parameters -> unit vector of this set, shape (n_dims,)."""
        return np.array([p.to_unit(getattr(params, p.name)) for p in self.parameters])

    def with_added(self, name: str) -> ParameterSet:
        return ParameterSet(f"{self.name}+{name}", (*self.names, lookup(name).name), self.scale)

    def without(self, name: str) -> ParameterSet:
        removed = lookup(name).name
        if removed not in self.names:
            raise KeyError(f"{removed!r} is not in set {self.name!r}")
        return ParameterSet(
            f"{self.name}-{removed}", tuple(n for n in self.names if n != removed), self.scale
        )


P1 = ParameterSet(
    "P1",
    ("psi", "a_swing", "a_shift", "lambda_footpitch", "k_r", "k_p", "phi_reset", "t_trans"),
)
"""Sec. VIII-A: the set all metaheuristics are compared on."""

REAL = ParameterSet("real", tuple(p.name for p in PARAMETERS if p.real_robot))
"""The starred parameters of Table I, optimised on the real robot (Sec. IX)."""

ALL = ParameterSet("all", tuple(p.name for p in TABLE_I))
"""Table I's 13 (the step adjustment's gains are added by name: ``add = [...]``)."""

PARAMETER_SETS: dict[str, ParameterSet] = {s.name: s for s in (P1, REAL, ALL)}


def parameter_set(name: str) -> ParameterSet:
    """A named set: ``P1``, ``real`` or ``all`` (case-insensitive)."""
    for key, value in PARAMETER_SETS.items():
        if key.lower() == name.strip().lower():
            return value
    raise KeyError(unknown_name("parameter set", name, PARAMETER_SETS))
