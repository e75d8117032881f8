"""A trial's definition as data: the robot, its world, the objective, the walk's limits.

- :mod:`.robot`: which robot walks (a robot of ``gaitopt.robots``, its overrides);
- :mod:`.world`: the sizes of every random disturbance;
- :mod:`.objective`: what scores the walks of one evaluation (a registry);
- :mod:`.trial`: :class:`TrialDefinition`, all of it with the walk's distance, time
  limit, feedback switches and physics steps.

Nothing here imports MuJoCo: configurations, robot mode and the store read it.
"""

from gaitopt.definition.objective import OBJECTIVES, ObjectiveSpec
from gaitopt.definition.robot import RobotChoice
from gaitopt.definition.trial import TrialDefinition
from gaitopt.definition.world import NOMINAL, NONE, World

__all__ = [
    "NOMINAL",
    "NONE",
    "OBJECTIVES",
    "ObjectiveSpec",
    "RobotChoice",
    "TrialDefinition",
    "World",
]
