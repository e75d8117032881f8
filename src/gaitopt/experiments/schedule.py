"""How long an experiment's trials take on W workers: its batches and the machine's load.

The dry run's range (``gaitopt experiment NAME --dry-run``). Two things keep an
experiment from running at ``core-seconds / W``:

- **The batch structure.** An episode's optimiser asks for a batch (PGRL 2: 1 to 10
  trials; PSO: its swarm) and waits for all of it before it asks again, and an
  episode's re-evaluations start when its search ends. All episodes of all runs share
  one executor, first come first served (``engine.py``), so workers idle only when
  every episode is waiting for the last trials of a batch. :func:`makespan_s`
  simulates exactly that schedule.
- **The machine.** Other processes take their share of the cores (the load
  average), and processes side by side slow each other down (shared caches and
  memory bandwidth: ``cpu_efficiency`` in docs/BENCHMARKS.md, 0.78 to 0.95 for two
  workers on the development machine).

Both bounds assume trials as long as the calibration's (the start gait's); an
optimised gait walks faster and a fall ends a trial early, so a search's trials are
usually shorter.
"""

from __future__ import annotations

import heapq
import os
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

CPU_EFFICIENCY_SIDE_BY_SIDE = 0.78
"""CPU s of a lone trial / CPU s of a trial beside others: the lowest docs/BENCHMARKS.md
measured for two workers (run A; B 0.88, C 0.92, D 0.95). Used for the high bound
only, and only with two or more workers."""

START_S = 2.0
"""Seconds to start the command and its workers (interpreter, imports, MuJoCo model
compilation); workers start side by side. High bound only."""

DRIVER_S_PER_TRIAL = 0.005
"""The driver's seconds per trial (SQLite commit, the optimiser, the pool); docs/
BENCHMARKS.md measured 2.3 s of driver CPU for 1000 trials. High bound only; it
matters for synthetic problems, whose trials cost less."""


@dataclass(frozen=True)
class Chain:
    """One episode's work in order: batches of trials that may run side by side.

    Attributes:
        trial_s: seconds of one trial on a free core.
        batches: trial counts; batch k+1 starts when the last trial of batch k ends.
    """

    trial_s: float
    batches: tuple[int, ...]

    @property
    def trials(self) -> int:
        return sum(self.batches)


def episode_batches(config: Any, seed: int = 0) -> tuple[int, ...]:
    """The batch sizes ``config``'s optimiser asks for in one episode (episode 0).

    Told seeded noise around 1.2 (a walking gait's fitness, ``numpy.random.default_rng
    (seed)``): PGRL's sequential sampling re-asks by the values it gets, so the real
    episodes' batches differ a little; PGRL without it and PSO ask fixed batches.
    """
    from gaitopt.experiments.engine import registry_optimizer

    optimizer = registry_optimizer(config, 0)
    rng = np.random.default_rng(seed)
    sizes: list[int] = []
    told = 0
    while told < config.budget_trials:
        requests = optimizer.ask(config.budget_trials - told)
        for request in requests:
            optimizer.tell(request.id, float(rng.normal(1.2, 0.05)))
        sizes.append(len(requests))
        told += len(requests)
    return tuple(sizes)


def plan_chains(plan: Any, trial_s: float) -> list[Chain]:
    """The episodes of one run as chains: its search batches, then its K*R re-evaluations.

    The hand-tuned reference is one batch of E*K*R re-evaluations. Every episode of a
    run gets episode 0's batches (see :func:`episode_batches`).
    """
    config, p = plan.config, plan.config.protocol
    reevals = 0 if plan.search_only else p.top_k * p.reevals
    if config.is_reference:
        return [] if plan.search_only else [Chain(trial_s, (p.episodes * reevals,))]
    search = episode_batches(config)
    tail = (reevals,) if reevals else ()
    return [Chain(trial_s, search + tail) for _ in range(p.episodes)]


def makespan_s(chains: Sequence[Chain], workers: int) -> float:
    """Seconds until the last trial ends: ``workers`` workers, first come first served.

    Every chain's first batch is queued at time 0 (in order), a chain's next batch when
    its previous batch's last trial ends; a free worker takes the oldest queued trial.
    """
    queue: deque[int] = deque()
    position = [0] * len(chains)
    in_batch = [0] * len(chains)

    def queue_batch(c: int) -> None:
        while position[c] < len(chains[c].batches) and chains[c].batches[position[c]] == 0:
            position[c] += 1
        if position[c] < len(chains[c].batches):
            in_batch[c] = chains[c].batches[position[c]]
            queue.extend([c] * in_batch[c])

    for c in range(len(chains)):
        queue_batch(c)
    running: list[tuple[float, int, int]] = []  # (end time, order, chain)
    now, order, free = 0.0, 0, max(1, workers)
    while queue or running:
        while free and queue:
            c = queue.popleft()
            heapq.heappush(running, (now + chains[c].trial_s, order, c))
            order += 1
            free -= 1
        now, _, c = heapq.heappop(running)
        free += 1
        in_batch[c] -= 1
        if in_batch[c] == 0:
            position[c] += 1
            queue_batch(c)
    return now


@dataclass(frozen=True)
class Machine:
    """What the dry run assumes of the machine.

    Attributes:
        cores: CPU cores.
        workers: worker processes the run will use (``--workers``).
        load: the load when the dry run ran: the highest of the 1-, 5- and 15-minute
            load averages (a load that has just dipped tends to come back).
    """

    cores: int
    workers: int
    load: float

    @property
    def parallel(self) -> int:
        """Trials that run at the same time: the workers, at most one per core."""
        return max(1, min(self.workers, self.cores))

    @property
    def share(self) -> float:
        """The part of a core one worker gets at this load (1: a core of its own).

        The load's processes and the workers share the cores evenly.
        """
        return min(1.0, self.cores / max(self.load + self.workers, 1e-9))

    @property
    def side_by_side(self) -> float:
        """CPU efficiency of the workers beside each other (high bound)."""
        return CPU_EFFICIENCY_SIDE_BY_SIDE if self.parallel > 1 else 1.0


def this_machine(workers: int) -> Machine:
    """The cores and the highest load average now (0 where the system has none)."""
    try:
        load = max(os.getloadavg())
    except (AttributeError, OSError):
        load = 0.0
    return Machine(os.cpu_count() or 1, workers, float(load))


@dataclass(frozen=True)
class WallRange:
    """Seconds an experiment takes: on a quiet machine, and at the load of the dry run.

    Attributes:
        quiet_s: the batches on ``parallel`` free cores, nothing else running, no
            start-up: the least it takes with trials as long as the calibration's.
        loaded_s: the same schedule with each trial taking ``1 / (share *
            side_by_side)`` times as long, plus start-up and the driver's own time.
        busy: the fraction of the quiet schedule's worker time spent in trials (what
            the batch structure allows; 1: always every worker busy).
    """

    quiet_s: float
    loaded_s: float
    busy: float


def wall_range(chains: Sequence[Chain], machine: Machine) -> WallRange:
    """The range of :class:`WallRange` for ``chains`` on ``machine``."""
    if not chains or not any(c.trials for c in chains):
        return WallRange(0.0, 0.0, 1.0)
    quiet = makespan_s(chains, machine.parallel)
    slow = 1.0 / (machine.share * machine.side_by_side)
    trials = sum(c.trials for c in chains)
    driver = trials * DRIVER_S_PER_TRIAL / machine.share
    loaded = max(quiet * slow, driver) + START_S / machine.share
    work = sum(c.trials * c.trial_s for c in chains)
    return WallRange(quiet, loaded, work / (machine.parallel * quiet) if quiet > 0 else 1.0)
