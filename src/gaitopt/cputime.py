"""The clock of in-process measurements: what ``gaitopt bench`` and the cost estimate
of ``gaitopt experiment --dry-run`` time trials with."""

from __future__ import annotations

import time

cpu_clock = time.process_time
"""This process's CPU time (s), not wall time.

On a loaded machine wall time also counts the time other processes held the core;
CPU time does not (caches and memory bandwidth are still shared). Parallel and
episode figures are wall times: there, waiting is part of the cost.
"""
