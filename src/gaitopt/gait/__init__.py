"""The open-loop gait engine (Sec. IV) and its feedback (Sec. V): pure maths, no MuJoCo.

- :mod:`.clock`: the central clock, leg phases, phase reset with its linear fade.
- :mod:`.primitives`: weight shift, shortening, loading, swing, foot terms, arms, fade-in.
- :mod:`.kinematics`: the abstract leg (extension, leg angle, foot angle) <-> joint angles.
- :mod:`.feedback`: gyro P-control and foot-contact detection.
- :mod:`.engine`: one control tick, (time, sensors) -> joint targets.
"""
