"""How the paper labels each shipped configuration on its figures' axes.

Fig. 2 names the metaheuristics; Fig. 3 names phase resetting (PR), sequential
sampling (SS) and the adaptive step size (AS); Sec. VIII-C's sets are P1 with one
parameter added or removed, written with the paper's symbols. The shipped files
beyond the paper (peers, confirm, fair, tuning, robust, real-race-cma) name each
method as its documentation does, with what sets it apart within its file (a budget,
the objective); the run's own name stays in the tables beside it. A configuration of
a user's own file keeps its name.
"""

from __future__ import annotations

from gaitopt.numbering import shown
from gaitopt.params import PARAMETER_BY_NAME

PAPER_LABELS: dict[str, str] = {
    # Fig. 2
    "random": "Random",
    "pgrl": "PGRL",
    "pgrl1": "PGRL 1",
    "pgrl2": "PGRL 2",
    "pso1": "PSO 1",
    "pso2": "PSO 2",
    "hand-tuned": "hand-tuned",
    # Fig. 3
    "pgrl-pr": "PR",
    "pgrl-nopr": "no PR",
    "pgrl-ss-pr": "SS, PR",
    "pgrl-ss-nopr": "SS, no PR",
    "pgrl-ss-as-pr": "SS, AS, PR",
    "pgrl-ss-as-nopr": "SS, AS, no PR",
    # Sec. IX
    "real-robot": "PGRL 2, real set",
    # peers.toml
    "cmaes": "CMA-ES",
    "optuna-tpe": "Optuna TPE",
    "nevergrad-tbpsa": "Nevergrad TBPSA",
    "race-cma": "race-cma",
    "race-cma-200": "race-cma, 200 trials",
    # confirm.toml
    "confirm-race-cma": "race-cma",
    "confirm-pgrl": "PGRL",
    "confirm-race-cma-200": "race-cma, 200 trials",
    "confirm-pso1-200": "PSO 1, 200 trials",
    # fair.toml: every method at 200 trials from the hand-tuned gait
    "fair-race-cma": "race-cma",
    "fair-pgrl": "PGRL",
    "fair-pgrl1": "PGRL 1",
    "fair-pgrl2": "PGRL 2",
    "fair-pso1": "PSO 1",
    "fair-pso2": "PSO 2",
    "fair-random": "Random",
    "successor-race-cma2": "race-cma2",
    "successor-race-cma2-1000": "race-cma2, 1000 trials",
    # successor-ablation.toml: race-cma2 with one change taken out
    "ablation-no-first-step": "race-cma2 without its first step",
    "ablation-no-mean-rate": "race-cma2 without its mean rate",
    "ablation-no-radial": "race-cma2 without its radial term",
    "first-step-only": "race-cma with race-cma2's first step",
    # successor-mirrored.toml: race-cma2 with mirrored candidates
    "successor-race-cma3": "race-cma3",
    # confirm-mirrored.toml: race-cma3 and race-cma2 side by side, 20 episodes each
    "confirm-race-cma3-200": "race-cma3 (confirm-mirrored)",
    "confirm-race-cma2-200": "race-cma2 (confirm-mirrored)",
    # successor-lookahead.toml: race-cma3 with the fall model read nearer the mean early
    "lookahead-race-cma4": "race-cma4",
    # confirm-lookahead.toml: race-cma4 and race-cma2 side by side, 30 episodes each
    "confirm-race-cma4-200": "race-cma4 (confirm-lookahead)",
    "confirm-lookahead-race-cma2-200": "race-cma2 (confirm-lookahead)",
    # successor-wide.toml: race-cma4 with a wide first step, narrowed where it falls
    "wide-race-cma5": "race-cma5",
    # successor-clip.toml: race-cma5 with candidates clipped onto the box's walls
    "clip-race-cma6-1000": "race-cma6",
    # successor-short-race.toml: race-cma6 with a shorter race below 800 trials
    "short-race-cma7": "race-cma7",
    # tuning.toml, robust.toml, real-race-cma.toml
    "race-cma-sigma003": "race-cma, σ0 = 0.03",
    "race-cma-robust": "race-cma, robust",
    "pgrl2-robust": "PGRL 2, robust",
    "race-cma-robust-step": "race-cma, robust, step",
    "real-race-cma": "race-cma, real set",
}


def label_for(configuration: str) -> str:
    """The axis label of a configuration (``P1+a_footpitch`` -> ``P1 + a_FootPitch``)."""
    if configuration in PAPER_LABELS:
        return PAPER_LABELS[configuration]
    for sign, word in (("+", "+"), ("-", "−")):
        head, sep, tail = configuration.partition(sign)
        if sep and head == "P1" and tail in PARAMETER_BY_NAME:
            return f"P1 {word} {PARAMETER_BY_NAME[tail].symbol}"
    return configuration


def is_reference(configuration: str) -> bool:
    """The box the others are compared against: P1 in Sec. VIII-C."""
    return configuration == "P1"


def shown_number(index: int) -> int:
    """The number a person reads for a stored index: episodes, trials and individuals
    are stored from 0 and shown from 1 (episode 0 is "episode 1"); the project's one
    convention, :func:`gaitopt.numbering.shown`."""
    return shown(index)


def distinct_labels(runs: list[tuple[str, str, str]]) -> list[str]:
    """One label per run of an experiment, no two alike.

    ``runs``: each run's (name in the store, configuration, label). Where runs of one
    configuration share a label (the same file run again with other overrides:
    ``pgrl-pr[budget_trials=20]`` and ``pgrl-pr[budget_trials=40]``), each gets what
    its name adds to the configuration (``PR [budget_trials=20]``); the tests and
    tables key their rows by label, so two alike would merge two runs.
    """
    count: dict[str, int] = {}
    for _, _, label in runs:
        count[label] = count.get(label, 0) + 1
    out = []
    for name, configuration, label in runs:
        extra = name.removeprefix(configuration).strip() if count[label] > 1 else ""
        out.append(f"{label} {extra}" if extra else label)
    if len(set(out)) < len(out):  # still alike (names that add nothing): the names
        return [f"{label} ({name})" for (name, _, label) in runs]
    return out
