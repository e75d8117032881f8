"""The world a trial walks in: the sizes of every random disturbance it draws from.

A trial draws one set of disturbances from its seed (``gaitopt.sim.disturbances``);
this value says how large each may be. The default sizes, and why:

- Gyro noise: the ADXRS150/300's rate noise density is about 0.05 deg/s/sqrt(Hz);
  over Jupp's ~40 Hz bandwidth that is 0.3 deg/s RMS, and a servo robot's frame
  vibrates: 0.6 deg/s (0.01 rad/s) white noise per reading, then saturated.
- FSR noise: hobby FSRs under a heel are noisy and nonlinear; 0.3 N white noise per
  reading on each sensor (the robot weighs 22 N).
- Servo gain spread: RC servos of one type differ in their position loop's
  stiffness; each servo's kp is scaled by a factor uniform in [0.85, 1.15].
- Servo zero offsets: horn calibration is good to about a spline tooth; each
  servo's zero is off by a normal with 0.5 deg standard deviation.
- Carpet: friction coefficient uniform in [0.65, 0.95] (carpet on carbon soles);
  contact stiffness: the contact time constant uniform in [4, 10] ms (a carpet
  gives a little); unevenness: the floor under the trial is tilted by up to 0.6 deg
  in a random direction (a field laid on an uneven hall floor).
- Pushes: contact with a safety lace, cables, the air: horizontal pushes on the
  trunk at random times (on average one every 4 s), each of a random direction,
  uniform magnitude up to 1.5 N (7% of the robot's weight) for 0.1 s.

Backlash is the robot's (its servos' gear play), not the world's.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from gaitopt.names import unknown as unknown_name


@dataclass(frozen=True)
class World:
    """Sizes of the random disturbances of a trial (see the module docstring).

    Attributes:
        gyro_noise_radps: white noise per gyro reading (rad/s).
        fsr_noise_n: white noise per heel force reading, per sensor (N).
        servo_gain_spread: each servo's kp scaled by uniform [1 - s, 1 + s].
        servo_offset_std_rad: each servo's zero off by a normal of this deviation.
        friction_range: floor friction coefficient, uniform in [low, high].
        contact_timeconst_range_s: the floor's contact time constant, uniform (s).
        floor_tilt_max_rad: the floor tilted by uniform [0, max] in a random direction.
        push_rate_hz: pushes on the trunk arrive as a Poisson process of this rate.
        push_force_max_n: each push's magnitude uniform in [0, max] (N), horizontal.
        push_duration_s: how long each push lasts.
    """

    gyro_noise_radps: float = 0.01
    fsr_noise_n: float = 0.3
    servo_gain_spread: float = 0.15
    servo_offset_std_rad: float = math.radians(0.5)
    friction_range: tuple[float, float] = (0.65, 0.95)
    contact_timeconst_range_s: tuple[float, float] = (0.004, 0.010)
    floor_tilt_max_rad: float = math.radians(0.6)
    push_rate_hz: float = 0.25
    push_force_max_n: float = 1.5
    push_duration_s: float = 0.1

    def scaled(self, factor: float) -> World:
        """All sizes times ``factor`` (0 switches every disturbance off).

        Ranges shrink towards their middle; the push rate stays (or is 0 with
        ``factor`` 0), the push duration stays.
        """
        lo_f, hi_f = self.friction_range
        mid_f = 0.5 * (lo_f + hi_f)
        lo_t, hi_t = self.contact_timeconst_range_s
        mid_t = 0.5 * (lo_t + hi_t)
        return World(
            gyro_noise_radps=self.gyro_noise_radps * factor,
            fsr_noise_n=self.fsr_noise_n * factor,
            servo_gain_spread=self.servo_gain_spread * factor,
            servo_offset_std_rad=self.servo_offset_std_rad * factor,
            friction_range=(mid_f - (mid_f - lo_f) * factor, mid_f + (hi_f - mid_f) * factor),
            contact_timeconst_range_s=(
                mid_t - (mid_t - lo_t) * factor,
                mid_t + (hi_t - mid_t) * factor,
            ),
            floor_tilt_max_rad=self.floor_tilt_max_rad * factor,
            push_rate_hz=self.push_rate_hz * (1.0 if factor > 0 else 0.0),
            push_force_max_n=self.push_force_max_n * factor,
            push_duration_s=self.push_duration_s,
        )

    def problems(self) -> list[str]:
        """Why this world cannot be simulated, one phrase per field (empty: it can)."""
        out = []
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            values = value if isinstance(value, tuple) else (value,)
            if not all(isinstance(v, int | float) and math.isfinite(v) for v in values):
                out.append(f"{f.name} must be finite, got {value!r}")
            elif any(v < 0 for v in values):
                out.append(f"{f.name} must not be negative, got {value!r}")
            elif isinstance(value, tuple) and value[0] > value[1]:
                out.append(f"{f.name}: low {value[0]:g} is above high {value[1]:g}")
        if not out:
            if self.friction_range[0] <= 0.0:
                out.append(f"friction_range must be above 0, got {self.friction_range!r}")
            if self.contact_timeconst_range_s[0] <= 0.0:
                out.append("contact_timeconst_range_s must be above 0")
            if self.servo_gain_spread >= 1.0:
                out.append(f"servo_gain_spread must be below 1, got {self.servo_gain_spread:g}")
            if self.floor_tilt_max_rad > math.radians(10.0):
                out.append("floor_tilt_max_rad must be at most 10 deg (0.1745 rad)")
            if self.push_rate_hz > 10.0:
                out.append(f"push_rate_hz must be at most 10, got {self.push_rate_hz:g}")
            if self.push_force_max_n > 100.0:
                out.append(f"push_force_max_n must be at most 100 N, got {self.push_force_max_n:g}")
            if not 0.0 < self.push_duration_s <= 5.0:
                out.append(f"push_duration_s must be in (0, 5] s, got {self.push_duration_s:g}")
        return out

    def as_dict(self) -> dict[str, Any]:
        """JSON values: ranges as two-element lists."""
        return {
            k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(self).items()
        }


NOMINAL = World()
"""The fitness's world (Sec. VI's trials, and the study's)."""

NONE = NOMINAL.scaled(0.0)
"""No disturbances: a deterministic trial whatever the seed."""

RANGE_FIELDS = frozenset(
    f.name for f in dataclasses.fields(World) if isinstance(getattr(NOMINAL, f.name), tuple)
)


def world_from_dict(values: Mapping[str, Any], base: World = NOMINAL) -> World:
    """``base`` with the fields of ``values`` replaced (ranges as two numbers).

    Raises:
        ValueError: an unknown field, a range that is not two numbers, or a world
            that cannot be simulated (:meth:`World.problems`); the message names it.
    """
    known = {f.name for f in dataclasses.fields(World)}
    changes: dict[str, Any] = {}
    for key, value in values.items():
        if key not in known:
            raise ValueError(unknown_name("field", key, sorted(known)))
        if key in RANGE_FIELDS:
            if (
                not isinstance(value, list | tuple)
                or len(value) != 2
                or not all(_is_number(v) for v in value)
            ):
                raise ValueError(f"{key} must be two numbers [low, high], got {value!r}")
            changes[key] = (float(value[0]), float(value[1]))
        else:
            if not _is_number(value):
                raise ValueError(f"{key} must be a number, got {value!r}")
            changes[key] = float(value)
    world = dataclasses.replace(base, **changes)
    problems = world.problems()
    if problems:
        raise ValueError(problems[0])
    return world


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float)
