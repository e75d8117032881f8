"""Ask/tell optimisers on [0, 1]^N, independent of the robot (see :mod:`gaitopt.optim.base`)."""

from gaitopt.optim.base import Optimizer, Recommendation, Request

__all__ = ["Optimizer", "Recommendation", "Request"]
