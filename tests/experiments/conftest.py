from __future__ import annotations

from pathlib import Path

import pytest

SYNTHETIC_TOML = """
description = "synthetic configurations for the engine's tests"

[defaults]
budget_trials = {budget}
problem = {{ name = "cliff", n_dims = 4 }}
protocol = {{ episodes = {episodes}, top_k = 3, reevals = 3 }}

[[configuration]]
name = "syn-pgrl2"
optimizer = {{ method = "pgrl", preset = "pgrl2" }}

[[configuration]]
name = "syn-pso2"
optimizer = {{ method = "pso", preset = "pso2" }}
start = "random"
"""


def write_synthetic(path: Path, budget: int = 60, episodes: int = 2) -> Path:
    path.write_text(SYNTHETIC_TOML.format(budget=budget, episodes=episodes))
    return path


@pytest.fixture
def synthetic_toml(tmp_path: Path) -> Path:
    return write_synthetic(tmp_path / "synthetic.toml")
