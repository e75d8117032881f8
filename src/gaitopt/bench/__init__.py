"""What a simulated trial costs: the measurements behind ``gaitopt bench``.

Every rate is the best of a few repeats (the least disturbed by other load), and
every comparison is measured in the same run, interleaved, on the same model
(``docs/BENCHMARKS.md`` has the figures and what they mean):

- :mod:`.throughput`: ``physics_steps_per_s``, ``trial_steps_per_s``, ``ratio``,
  ``replay_steps_per_s``, ``replay_ratio`` (one core, CPU time);
- :mod:`.parallel`: ``parallel_efficiency``, ``cpu_efficiency``, ``peak_rss_mb`` of
  an episode-like batch on 1..W worker processes;
- :mod:`.episode`: ``episode_wall_s`` (``gaitopt optimize --config pgrl2`` end to
  end, storage included), the bound its batches put on parallel efficiency, and
  trial cost against ``d_exp``;
- :mod:`.report`: all of it for ``gaitopt bench``.

``gaitopt experiment --dry-run``'s estimate is :mod:`gaitopt.experiments.estimate`.
"""

from gaitopt.bench.episode import (
    EPISODE_TRIALS,
    d_exp_growth,
    episode_batches,
    episode_schedule_bound,
    episode_wall_s,
    makespan,
)
from gaitopt.bench.parallel import (
    MeasuredObjective,
    episode_like_batch,
    machine_ceiling,
    parallel,
    run_batch,
)
from gaitopt.bench.report import QUICK, format_result, main_args, run_all
from gaitopt.bench.throughput import (
    physics_steps_per_s,
    record_trial,
    replay,
    replay_wall_s,
    solver_iterations_per_step,
    step_stats,
    throughput,
    trial_steps_per_s,
)
from gaitopt.cputime import cpu_clock

__all__ = [
    "EPISODE_TRIALS",
    "QUICK",
    "MeasuredObjective",
    "cpu_clock",
    "d_exp_growth",
    "episode_batches",
    "episode_like_batch",
    "episode_schedule_bound",
    "episode_wall_s",
    "format_result",
    "main_args",
    "makespan",
    "machine_ceiling",
    "parallel",
    "physics_steps_per_s",
    "record_trial",
    "replay",
    "replay_wall_s",
    "solver_iterations_per_step",
    "step_stats",
    "run_all",
    "run_batch",
    "throughput",
    "trial_steps_per_s",
]
