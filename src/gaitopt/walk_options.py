"""What the options of ``gaitopt walk`` (and ``--set`` of ``gaitopt ablation``) describe:
the gait and the trial definition of a walk.

``gaitopt walk`` itself and its film and replay options (:mod:`gaitopt.report.cli`)
both read them here.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import TYPE_CHECKING

from gaitopt import limits
from gaitopt.argtypes import UsageError

if TYPE_CHECKING:
    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.params import GaitParams, Parameter


def parse_assignments(
    items: Sequence[str], parameters: tuple[Parameter, ...] | None = None
) -> dict[str, float]:
    """``["psi=1.8", "K^r=0.1"]`` -> ``{"psi": 1.8, "k_r": 0.1}``, each checked (against
    ``parameters``' ranges: a robot's scaled ones; default Table I's)."""
    from gaitopt.params import PARAMETERS, check_value
    from gaitopt.params import lookup as lookup_any

    table = {p.name: p for p in parameters or PARAMETERS}

    def lookup(name: str) -> Parameter:
        return table[lookup_any(name).name]

    values: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise UsageError(f"--set expects NAME=VALUE, got {item!r}")
        try:
            param = lookup(name)
        except KeyError as err:
            raise UsageError(err.args[0]) from None
        try:
            value = float(text)
        except ValueError:
            raise UsageError(f"--set {param.name}: {text!r} is not a number") from None
        try:
            check_value(param, value)
        except ValueError as err:
            raise UsageError(str(err)) from None
        if param.name in values:
            raise UsageError(
                f"--set {param.name} given twice ({values[param.name]:g} and {value:g}); "
                "give each parameter once"
            )
        values[param.name] = value
    return values


def walk_inputs(args: argparse.Namespace) -> tuple[GaitParams, TrialDefinition]:
    """The gait and trial definition that ``gaitopt walk``'s options describe."""
    from gaitopt.definition import world
    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.own_robot_cli import robot_of
    from gaitopt.params import scaled_defaults, with_overrides

    robot = robot_of(args)  # Jupp without --robot
    table = robot.description().parameters()
    start = scaled_defaults(robot.description().gait_scale())
    params = with_overrides(start, parse_assignments(args.set, table), table)
    for option, value, allowed in (
        ("--d-exp", args.d_exp, limits.D_EXP_M),
        ("--time-limit", args.time_limit, limits.TIME_LIMIT_S),
    ):
        why = allowed.problem(value)
        if why is not None:
            raise UsageError(f"{option} {why}")
    settings = TrialDefinition(
        robot=robot,
        d_exp_m=args.d_exp,
        time_limit_s=args.time_limit,
        gyro_feedback=not args.no_gyro,
        phase_reset=not args.no_phase_reset,
        step_feedback=args.step_feedback,
        world=world.NONE if args.no_disturbances else world.NOMINAL,
        physics_steps_per_tick=args.physics_steps_per_tick,
    )
    return params, settings
