"""run_trial's on_tick hook (what the video films with) leaves the trial unchanged."""

from __future__ import annotations

import math

from gaitopt.params import DEFAULTS
from gaitopt.sim.trial import TrialDefinition, run_trial


def test_on_tick_sees_every_tick_and_changes_nothing():
    settings = TrialDefinition(d_exp_m=0.2, time_limit_s=3.0)
    seen: list[float] = []

    def tick(robot, t_s):
        seen.append(t_s)
        assert robot.data.time > 0

    plain = run_trial(DEFAULTS, settings, 7)
    hooked = run_trial(DEFAULTS, settings, 7, on_tick=tick)
    assert {**hooked.as_dict(), "wall_s": 0} == {**plain.as_dict(), "wall_s": 0}
    assert seen and all(b > a for a, b in zip(seen[:-1], seen[1:], strict=True))
    assert math.isclose(seen[-1], hooked.time_s)
