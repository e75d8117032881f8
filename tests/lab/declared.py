"""A team's own walk engine for the tests: a declared 4-parameter space and a pretend robot.

The pretend robot walks a gait of the space deterministically (distance, time and a
fall are simple functions of its values), so that the same trials can be played by an
operator through the CLI, by a program-mode driver, and under kill -9, and compared.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitopt.lab import Measurement, TrackedTrial, TrialRequest
from gaitopt.lab.track import Track

D_EXP_M = 3.0
TRIALS = 6

SPACE_TOML = """
[[configuration]]
name = "quintic-walk"
optimizer = {{ method = "pgrl", preset = "pgrl2" }}
budget_trials = {trials}
start = "defaults"
trial = {{ d_exp_m = {d_exp} }}

[[configuration.parameter]]
name = "freq"
unit = "Hz"
low = 1.0
high = 3.0
default = 1.6

[[configuration.parameter]]
name = "foot_rise"
unit = "m"
low = 0.04
high = 0.12
default = 0.07

[[configuration.parameter]]
name = "kp_gain"
unit = "1"
low = 0.01
high = 10.0
default = 1.0
log = true

[[configuration.parameter]]
name = "torso_pitch"
unit = "rad"
low = -0.2
high = 0.2
fixed = 0.05
"""

NAMES = ("freq", "foot_rise", "kp_gain", "torso_pitch")
UNITS = {"freq": "Hz", "foot_rise": "m", "kp_gain": "1", "torso_pitch": "rad"}
SEARCHED = ("freq", "foot_rise", "kp_gain")
RANGES = {"freq": (1.0, 3.0), "foot_rise": (0.04, 0.12), "kp_gain": (0.01, 10.0)}


def write_space(path: Path, trials: int = TRIALS) -> Path:
    path.write_text(SPACE_TOML.format(trials=trials, d_exp=D_EXP_M), encoding="utf-8")
    return path


def walk(params: dict[str, float]) -> tuple[float, float, bool]:
    """The pretend robot: (distance m, time s, fell) of a gait, a pure function of it."""
    speed_mps = 0.1 + 0.1 * params["freq"] - 2.0 * abs(params["foot_rise"] - 0.08)
    if params["freq"] >= 1.6:
        return D_EXP_M, D_EXP_M / speed_mps, False
    distance_m = D_EXP_M * min(0.9, 0.5 * params["kp_gain"])  # slower steps: it falls
    return distance_m, distance_m / speed_mps, True


def track(params: dict[str, float]) -> tuple[Track, bool]:
    """The pretend robot's walk as a tracker sees it (4 Hz rows), and whether it fell."""
    distance_m, time_s, fell = walk(params)
    t = np.append(np.arange(0.0, time_s, 0.25), time_s)
    x = distance_m * t / time_s
    return Track(t, x, 0.02 * np.sin(t)), fell


def uses_track(trial: int) -> bool:
    """Even trials are recorded from a track, odd ones by numbers."""
    return trial % 2 == 0


class Engine:
    """A program-mode driver for the pretend robot; checks it gets the declared names."""

    def run_trial(self, request: TrialRequest) -> Measurement | TrackedTrial:
        params = request.params.as_dict()
        if tuple(params) != NAMES or request.units() != UNITS:
            raise RuntimeError(f"the driver got {params} in {request.units()}")
        if uses_track(request.trial):
            return TrackedTrial(*track(params))
        return Measurement(*walk(params))
