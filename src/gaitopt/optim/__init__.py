"""Ask/tell optimisers on [0, 1]^N, independent of the robot (see :mod:`gaitopt.optim.base`).

Public API::

    from gaitopt.optim import create, run, make_problem
    opt = create("pgrl", n_dims=8, budget=1000, seed=0, preset="pgrl2")
    result = run(opt, make_problem("cliff", 8), 1000)

Modules: ``base`` (protocol, run loop), ``pgrl``, ``pso``, ``random_search``,
``race_cma`` (gaitopt's own) with ``fall_model``,
``peers`` (optional extra ``[peers]``), ``problems``, ``registry``, ``evaluate``
(one run on a synthetic problem, as ``gaitopt optimize --problem`` runs it).
"""

from gaitopt.optim.base import (
    Optimizer,
    Progress,
    Recommendation,
    Request,
    RunResult,
    Trial,
    run,
    trial_seed,
)
from gaitopt.optim.peers import MissingExtraError
from gaitopt.optim.problems import make_problem, problem_names
from gaitopt.optim.registry import create, methods, presets

__all__ = [
    "MissingExtraError",
    "Optimizer",
    "Progress",
    "Recommendation",
    "Request",
    "RunResult",
    "Trial",
    "create",
    "make_problem",
    "methods",
    "presets",
    "problem_names",
    "run",
    "trial_seed",
]
