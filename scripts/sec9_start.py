"""The start gait of a Sec. IX run from the model: chosen by a rule, from an archive.

    python scripts/sec9_start.py docs/data/study/peers.jsonl.xz race-cma
    python scripts/sec9_start.py docs/data/robust/robust.jsonl.xz race-cma-robust \
        --like scripts/sec9/real-race-cma-from-model.toml --name real-race-cma-from-robust

The rule (fixed before any stand-in trial, scripts/sec9/*-from-model.toml): the
recommendation after the run's whole budget of the episode whose re-evaluation on the
model (``gaitopt reevaluate``'s ``recommended`` kind) had the highest mean; the gait a
team would take from the model. The archive is imported into a temporary database
(the committed file is not touched). Prints each episode's mean and falls, then the
chosen gait as a configuration's ``[configuration.base]`` table, every parameter in
physical units (the gait's parameters outside the run's set are the hand-tuned ones).
With ``--like TEMPLATE --name NAME`` it prints instead a whole configuration file: the
template's (a Sec. IX configuration of scripts/sec9/) with that name and this gait as
its base. Exit code 2 with one line for an archive or run that cannot give it.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import tomllib
from pathlib import Path

from gaitopt.experiments import archive
from gaitopt.experiments import config as cfg
from gaitopt.experiments.objectives import make_objective
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.reevaluate import RECOMMENDED, reevaluated
from gaitopt.numbering import shown


def choose(path: Path, run: str) -> tuple[list[tuple[int, float, int, int]], dict[str, float]]:
    """(per episode: (episode from 0, mean, falls, walks), the chosen gait in physical
    units).

    Raises:
        ValueError: an archive that does not import, an unknown run, or a run without
            re-evaluated recommendations at its budget for every planned episode
            (R walks each, the run's protocol).
    """
    with tempfile.TemporaryDirectory() as tmp, open_store(Path(tmp) / "a.sqlite") as store:
        archive.import_into(store, archive.read(path), str(path))
        infos = {r.name: r for r in store.runs()}
        if run not in infos:
            raise ValueError(f"{path}: no run {run!r}; it holds {', '.join(sorted(infos))}")
        info = infos[run]
        identity = info.identity
        budget = int(identity["budget_trials"])
        walks = reevaluated(store, run, RECOMMENDED, budget)
    by_episode: dict[int, list] = {}
    for w in walks:
        by_episode.setdefault(w.episode, []).append(w)
    # The rule compares every episode: a run whose re-evaluation is still under way
    # (some episodes, or some walks of one, missing) cannot give its gait yet.
    reevals = int(identity["protocol"]["reevals"])
    complete = sum(len(by_episode.get(e, ())) >= reevals for e in range(info.episodes_planned))
    if complete < info.episodes_planned:
        raise ValueError(
            f"{path}: run {run!r} has {complete} of {info.episodes_planned} episodes' "
            f"recommendations after {budget} trials re-evaluated {reevals} times "
            f"(gaitopt reevaluate --run {run} --at {budget})"
        )
    rows = [
        (e, statistics.fmean(w.fitness for w in ws), sum(w.fell for w in ws), len(ws))
        for e, ws in sorted(by_episode.items())
    ]
    best = max(rows, key=lambda r: (r[1], -r[0]))[0]
    x = by_episode[best][0].x
    objective = make_objective(cfg.from_identity(identity))
    params = objective.physical(x)
    if params is None:
        raise ValueError(f"{path}: run {run!r} is a synthetic problem, not a gait")
    return rows, params


def _toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise ValueError(f"cannot write {value!r} as TOML")


def configuration(template: Path, name: str, source: str, params: dict[str, float]) -> str:
    """The configuration file of ``template`` (one ``[[configuration]]``) renamed
    ``name``, its base the gait ``params``, its description naming ``source``."""
    data = tomllib.loads(template.read_text(encoding="utf-8"))
    (config,) = data["configuration"]
    config = {k: v for k, v in config.items() if k != "base"}
    config["name"] = name
    config["description"] = f"{config['description'].rsplit(' from ', 1)[0]} from {source}"
    lines = [
        f"# Written by scripts/sec9_start.py on the template {template.name}: the gait is",
        f"# {source} chosen by its rule (the recommendation after the run's budget of",
        "# the episode whose re-evaluation had the highest mean).",
        f"description = {_toml_value(f'Sec. IX from {source}')}",
        "",
        "[[configuration]]",
        *(f"{k} = {_toml_value(v)}" for k, v in config.items()),
        "",
        "[configuration.base]",
        *(f"{k} = {v!r}" for k, v in params.items()),
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("archive", type=Path, help="a gaitopt export archive (.jsonl.xz)")
    parser.add_argument("run", help="the run whose recommendation to take, e.g. race-cma")
    parser.add_argument("--like", type=Path, help="print a configuration like this one")
    parser.add_argument("--name", help="with --like: the configuration's name")
    args = parser.parse_args(argv)
    if (args.like is None) != (args.name is None):
        print("sec9_start: --like and --name go together", file=sys.stderr)
        return 2
    try:
        rows, params = choose(args.archive, args.run)
        if args.like is not None:
            source = f"the {args.run} gait of {args.archive.name}"
            print(configuration(args.like, args.name, source, params), end="")
            return 0
    except (ValueError, OSError, KeyError, tomllib.TOMLDecodeError, archive.ArchiveError) as exc:
        print(f"sec9_start: {exc}", file=sys.stderr)
        return 2
    best = max(rows, key=lambda r: (r[1], -r[0]))
    for episode, mean, falls, n in rows:
        mark = "  <- chosen" if episode == best[0] else ""
        print(f"# episode {shown(episode)}: mean {mean:.3f} over {n} walks, {falls} fell{mark}")
    print("[configuration.base]")
    for name, value in params.items():
        print(f"{name} = {value!r}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
