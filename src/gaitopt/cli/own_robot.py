"""The command line of a team's own robot: ``gaitopt robot-check FILE`` and the
robot :func:`gaitopt.cli.options.add_robot`'s ``--robot FILE`` names, for the commands
that simulate and for ``params``. The work is in :mod:`gaitopt.sim.robot_check` and
:mod:`gaitopt.robots.own`.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from gaitopt.cli.argtypes import UsageError

if TYPE_CHECKING:
    from gaitopt.definition.robot import RobotChoice
    from gaitopt.params import Parameter

EXIT_OK = 0
EXIT_PROBLEMS = 1
"""``robot-check`` found something that looks wrong (bad input is 2)."""


def robot_of(args: argparse.Namespace, *, must_stand: bool = True) -> RobotChoice:
    """The robot ``--robot`` names (Jupp without it); a robot that cannot stand is
    bad input. The option itself: :func:`gaitopt.cli.options.add_robot`.

    Raises:
        UsageError: a bad description or model, or a robot that collapses standing.
    """
    from gaitopt.definition.robot import NOMINAL, robot_from_file

    path = getattr(args, "robot", None)
    if path is None:
        return NOMINAL
    try:
        choice = robot_from_file(path)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if must_stand:
        from gaitopt.sim.robot_check import stand_problem

        why = stand_problem(choice)
        if why is not None:
            raise UsageError(why)
    return choice


def robot_override(args: argparse.Namespace) -> RobotChoice | None:
    """``--robot``'s robot for a configuration's trial, None without the option (the
    configuration's robot)."""
    return None if getattr(args, "robot", None) is None else robot_of(args)


def parameters_of(args: argparse.Namespace) -> tuple[tuple[Parameter, ...], str]:
    """The gait parameters scaled to ``--robot``'s robot, and a line saying how
    (empty for Jupp)."""
    choice = robot_of(args, must_stand=False)
    description = choice.description()
    scale = description.gait_scale()
    if scale.is_reference:
        return description.parameters(), ""
    line = (
        f"ranges scaled to robot {description.name} (legs {description.leg_length_m:.3f} m, "
        f"hips {2 * description.hip_half_width_m:.3f} m apart): times x{scale.time:.3f}, "
        f"step frequency x{1 / scale.time:.3f}, weight shift and leg spread x{scale.lateral:.3f}"
    )
    return description.parameters(), line


def _cmd_robot_check(args: argparse.Namespace) -> int:
    from gaitopt.sim.robot_check import check

    try:
        report = check(args.file)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    print(report.text())
    return EXIT_PROBLEMS if report.problems else EXIT_OK


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``robot-check`` to the ``gaitopt`` command's subcommands."""
    p = sub.add_parser(
        "robot-check",
        help="try a robot description: its mapping, standing, stepping, walking, and "
        "what looks wrong",
    )
    p.add_argument("file", help="the robot description (TOML beside its MJCF)")
    p.set_defaults(func=_cmd_robot_check)
