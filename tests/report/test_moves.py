"""Where the search moved each parameter: each episode's best individual against the
start, in fractions of Table I's ranges."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from gaitopt import params as gait_params
from gaitopt.experiments.opening import open_store
from gaitopt.report import moves
from tests.report.helpers import findings_of, run_group

P1 = list(gait_params.P1.names)


def start_unit(names):
    return gait_params.ParameterSet("x", tuple(names)).to_unit(gait_params.DEFAULTS)


def test_a_move_is_the_best_individual_minus_the_hand_tuned_start_in_the_unit_box():
    names = [*P1, "a_arms"]
    start = start_unit(names)
    shift = np.zeros(len(names))
    shift[names.index("a_swing")] = 0.2
    best = [start + shift * k for k in (0.5, 1.0, 1.5)]  # three episodes
    found = {m.parameter: m for m in moves.run_moves({"parameter_set": names}, best)}
    assert list(found) == names
    assert found["a_swing"].deltas == pytest.approx((0.1, 0.2, 0.3))
    assert found["a_swing"].median == pytest.approx(0.2)
    assert found["a_swing"].quartiles == pytest.approx((0.15, 0.25))
    assert found["a_arms"].deltas == pytest.approx((0.0, 0.0, 0.0))


def test_the_start_is_the_configurations_base_not_always_the_hand_tuned_gait():
    names = ["psi", "a_swing"]
    base = {"a_swing": gait_params.PARAMETER_BY_NAME["a_swing"].low}
    identity = {"parameter_set": names, "base": [["a_swing", base["a_swing"]]]}
    [_, swing] = moves.run_moves(identity, [[0.5, 0.25]])
    assert swing.deltas == pytest.approx((0.25,))  # from the low end (0), not the default


def test_a_declared_space_or_a_vector_of_the_wrong_length_is_refused():
    with pytest.raises(ValueError, match="declared space"):
        moves.run_moves({"parameter_set": P1, "space": {"parameters": []}}, [[0.5] * 8])
    with pytest.raises(ValueError, match="synthetic problem"):
        moves.run_moves({"parameter_set": P1, "problem": {"name": "cliff"}}, [[0.5] * 3])
    with pytest.raises(ValueError):
        moves.run_moves({"parameter_set": P1}, [[0.5] * 7])


def test_the_best_of_each_episode_is_its_first_ranked_individual_in_episode_order():
    def ind(episode, rank, x):
        return SimpleNamespace(episode=episode, rank=rank, x=(x,))

    stored = [ind(1, 1, 0.9), ind(1, 0, 0.7), ind(0, 0, 0.2), ind(0, 1, 0.1)]
    assert moves.best_of_each_episode(stored) == [(0.2,), (0.7,)]


def test_the_table_has_a_column_per_searched_parameter_in_table_one_order():
    text = moves.table(
        {
            "P1+a_arms": [moves.Move("a_arms", (0.1, 0.3)), moves.Move("psi", (-0.1, -0.1))],
            "P1-psi": [moves.Move("a_swing", (0.2, 0.2))],
        }
    )
    header, _, first, second, *_ = text.splitlines()
    assert header == "| configuration | episodes | ψ | a_Swing | a_Arms |"
    assert first == "| P1+a_arms | 2 | -0.10 [-0.10, -0.10] |  | +0.20 [+0.15, +0.25] |"
    assert second == "| P1-psi | 2 |  | +0.20 [+0.20, +0.20] |  |"
    # at most per_table columns a table, a row per run in each
    first_table, second_table, note = moves.table(
        {"P1-psi": [moves.Move("a_swing", (0.2,)), moves.Move("a_arms", (0.1,))]}, per_table=1
    ).split("\n\n")
    assert first_table.splitlines()[0] == "| configuration | episodes | a_Swing |"
    assert second_table.splitlines()[2] == "| P1-psi | 1 | +0.10 [+0.10, +0.10] |"
    assert note.startswith("Each episode's best individual")
    with pytest.raises(ValueError, match="per_table"):
        moves.table({}, per_table=0)


PARAMS_TOML = """
description = "a tiny Sec. VIII-C"
[defaults]
budget_trials = 4
start = "hand-tuned"
optimizer = { method = "pgrl", preset = "pgrl2" }
trial = { d_exp_m = 0.3, time_limit_s = 8.0 }
protocol = { episodes = 2, top_k = 2, reevals = 1 }
[[configuration]]
name = "P1"
parameters = { set = "P1" }
[[configuration]]
name = "P1+a_arms"
parameters = { set = "P1", add = ["a_arms"] }
"""


def test_findings_shows_each_params_runs_moves_from_its_stored_best(tmp_path, capsys):
    db = run_group(tmp_path, "params", PARAMS_TOML)
    out = findings_of(db, capsys)
    section = out.split("## Sec. VIII-C: where the search moved each parameter")[1]
    # the table (of its tables) that has a_Arms's column
    [arms_table] = [t for t in section.strip().split("\n\n") if "| a_Arms |" in t]
    lines = arms_table.splitlines()
    header = [c.strip() for c in lines[0].split("|")]
    [row] = [line for line in lines if line.startswith("| P1+a_arms |")]
    cells = [c.strip() for c in row.split("|")]
    with open_store(db, read_only=True) as store:
        info = next(i for i in store.runs() if i.name == "P1+a_arms")
        best = moves.best_of_each_episode(store.individuals("P1+a_arms"))
    [*_, arms] = moves.run_moves(info.identity, best)
    q1, q3 = arms.quartiles
    assert row.startswith("| P1+a_arms | 2 |")
    assert cells[header.index("a_Arms")] == f"{arms.median:+.2f} [{q1:+.2f}, {q3:+.2f}]"
    p1_row = next(line for line in lines if line.startswith("| P1 |"))
    assert [c.strip() for c in p1_row.split("|")][header.index("a_Arms")] == ""  # not searched


def test_findings_leaves_a_synthetic_params_group_out_of_the_moves(tmp_path, capsys):
    db = run_group(
        tmp_path,
        "params",
        'description = "a synthetic params group"\n[defaults]\nbudget_trials = 20\n'
        'problem = { name = "cliff", n_dims = 3 }\n'
        "protocol = { episodes = 2, top_k = 2, reevals = 1 }\n"
        '[[configuration]]\nname = "P1"\noptimizer = { method = "random" }\n',
    )
    out = findings_of(db, capsys)
    assert "## Sec. VIII-C: every parameter set against P1" in out
    assert "where the search moved" not in out
