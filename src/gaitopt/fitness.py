"""The trial fitness of Sec. VI.

    f(d, v) = v / v_max * d / d_exp     if d < d_exp  (the robot fell or ran out of time)
    f(d, v) = v / v_max + 1             otherwise     (a bonus of +1 for not falling)

``v = d / t`` is the average speed over the whole trial, start-up included, and
``v_max = 0.5 m/s`` (derived in ``shared/design/gait-engine.md`` from the paper's
real-robot numbers: 3 m in 11.5 s gave f = 1.52).
"""

from __future__ import annotations

import math

V_MAX_MPS = 0.5
"""Speed that is never exceeded; normalises the fitness (m/s)."""


def fitness(
    distance_m: float, time_s: float, d_exp_m: float, v_max_mps: float = V_MAX_MPS
) -> float:
    """Fitness of one trial that covered ``distance_m`` in ``time_s``.

    Args:
        distance_m: distance walked (m), >= 0.
        time_s: duration of the trial (s), > 0.
        d_exp_m: the experimental distance d_exp (m), > 0.
        v_max_mps: normalising speed v_max (m/s), > 0.

    Returns:
        f in [0, 1) for a trial that did not reach d_exp, >= 1 for one that did.
    """
    for name, value in (("distance_m", distance_m), ("time_s", time_s), ("d_exp_m", d_exp_m)):
        if not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value!r}")
    if distance_m < 0.0:
        raise ValueError(f"distance_m must be >= 0, got {distance_m}")
    if time_s <= 0.0 or d_exp_m <= 0.0 or v_max_mps <= 0.0:
        raise ValueError("time_s, d_exp_m and v_max_mps must be > 0")
    speed = distance_m / time_s
    if distance_m < d_exp_m:
        return speed / v_max_mps * distance_m / d_exp_m
    return speed / v_max_mps + 1.0
