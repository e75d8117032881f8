"""The clock of the in-process measurements."""

from __future__ import annotations

import time

EPISODE_TRIALS = 1000
"""The paper's budget of one episode."""

cpu_clock = time.process_time
"""The clock of the in-process rates: this process's CPU time, not wall time.

On a loaded machine wall time also counts the time other processes held the core;
CPU time does not (caches and memory bandwidth are still shared). Parallel and
episode figures are wall times: there, waiting is part of the cost.
"""
