"""The simulation's time discretisation: physics steps per control tick.

A trial setting (``TrialDefinition.physics_steps_per_tick``), so that a run keeps the
model it was stored with; the timestep itself follows from the robot's control rate
(``RobotDescription.physics_timestep_s``).
"""

from __future__ import annotations

PHYSICS_STEPS_PER_TICK = 3
"""Physics steps per 83 Hz control tick by default: a timestep of 4.016 ms.

Chosen by measured fidelity against the 2.008 ms model (``bench/timestep_fidelity.py``,
docs/robot.md).
"""

LEGACY_PHYSICS_STEPS_PER_TICK = 6
"""The steps per tick of every run stored before the setting existed (2.008 ms).

A stored run identity without ``physics_steps_per_tick`` was simulated with this.
"""

MAX_PHYSICS_STEPS_PER_TICK = 24
"""The finest model a trial setting may ask for (0.5 ms): finer only costs time."""
