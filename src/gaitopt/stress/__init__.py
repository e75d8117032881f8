"""Stress tests: gaits walked over a ladder of robots and worlds (``gaitopt stress``).

- :mod:`.conditions`: a condition is a robot variant in a world; the default ladder
  and family files (listed or sampled);
- :mod:`.gaits`: where the gaits come from (the hand-tuned gait, ``--set``, a JSON
  file, stored runs' recommendations);
- :mod:`.walks`: the paired walks and each cell's falls (Wilson's interval) and speed.
"""
