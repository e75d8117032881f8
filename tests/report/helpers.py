"""Running a group of configurations, then ``gaitopt findings`` on it (not in src)."""

from __future__ import annotations

from pathlib import Path

import pytest


def run_group(folder: Path, group: str, toml: str, db: Path | None = None) -> Path:
    """``gaitopt experiment`` of ``toml`` as the group ``group`` (the file's stem) into
    ``db`` (default: ``folder/GROUP.sqlite``), one worker, quiet; the store's path."""
    from gaitopt.cli import main

    config = folder / f"{group}.toml"
    config.write_text(toml)
    db = db or folder / f"{group}.sqlite"
    assert main(["experiment", str(config), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    return db


def findings_of(db: Path, capsys: pytest.CaptureFixture[str], *args: str) -> str:
    """What ``gaitopt findings --db DB ARGS`` prints (it must exit 0)."""
    from gaitopt.cli import main

    capsys.readouterr()
    assert main(["findings", "--db", str(db), *args]) == 0
    return capsys.readouterr().out


TINY_FROM_START = """
[defaults]
budget_trials = 200
start = "hand-tuned"
problem = { name = "cliff", n_dims = 3 }
protocol = { episodes = 2, top_k = 2, reevals = 2 }
"""
"""The defaults of a tiny group told 200 trials from its start (a synthetic cliff, two
episodes, K = R = 2): the 200-trial groups' conditions at a test's size."""


def one_run_group(description: str, name: str, optimizer: str) -> str:
    """The TOML of a group of one configuration ``name`` on :data:`TINY_FROM_START`;
    ``optimizer``: its inline table, e.g. ``{ method = "race-cma" }``."""
    return (
        f'description = "{description}"\n{TINY_FROM_START}[[configuration]]\n'
        f'name = "{name}"\noptimizer = {optimizer}\n'
    )


def reevaluate(folder: Path, db: Path, *groups: str) -> None:
    """``gaitopt reevaluate --group`` of each group :func:`run_group` wrote in ``folder``."""
    from gaitopt.cli import main

    for group in groups:
        config = str(folder / f"{group}.toml")
        assert main(["reevaluate", "--db", str(db), "--group", config, "--quiet"]) == 0


HIGH = tuple(1.40 + 0.005 * i for i in range(10))
"""Ten episode values well above :data:`LOW` (every pair's test at its smallest p)."""
LOW = tuple(1.20 + 0.005 * i for i in range(10))
MIXED = tuple(1.38 + 0.01 * i for i in range(10))
"""Ten episode values that overlap :data:`HIGH` (no difference found)."""


def twenty(values: tuple[float, ...]) -> tuple[float, ...]:
    """Twenty episode values: ten ``values`` and the same 0.001 higher."""
    return (*values, *(v + 0.001 for v in values))


def thirty(values: tuple[float, ...]) -> tuple[float, ...]:
    """Thirty episode values: ten ``values`` and the same 0.001 and 0.002 higher."""
    return (*values, *(v + 0.001 for v in values), *(v + 0.002 for v in values))


def episode_entry(run: str, values: tuple[float, ...], group: str):
    """The team table's entry of ``run`` (of ``group``) whose episode values at 200
    trials are ``values``: the recommendation re-evaluated 100 times, 1 fall."""
    from gaitopt.report import team

    return team.TeamEntry(run, "recommended", 200, values, group=group, falls=1, reevals=100)
