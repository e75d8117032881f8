"""Declared parameter spaces in configuration files: every field checked, and simulation.

A bad declaration is one line naming the file and the field, exit 2, nothing written.
A space of the paper's gait (a subset, other ranges inside Table I's, a log scale, a
fixed value) runs on the simulated robot with ``gaitopt optimize`` and ``experiment``.
"""

from __future__ import annotations

import json
import sqlite3

import pytest

from gaitopt import params as gait_params
from gaitopt.cli import main
from gaitopt.experiments import config as cfg
from tests.lab.declared import SPACE_TOML, write_space

HEAD = """
[[configuration]]
name = "quintic-walk"
optimizer = { method = "pgrl", preset = "pgrl2" }
budget_trials = 4
"""


def parameter(**fields: str | None) -> str:
    """One ``[[configuration.parameter]]`` table: a good one with ``fields`` changed.

    Values are TOML text (``'"Hz"'``, ``"nan"``); None leaves a field out.
    """
    table = {"name": '"freq"', "unit": '"Hz"', "low": "1.0", "high": "3.0", "default": "1.6"}
    table.update(fields)
    lines = [f"{key} = {value}" for key, value in table.items() if value is not None]
    return "\n".join(["[[configuration.parameter]]", *lines]) + "\n"


RISE = parameter(name='"foot_rise"', unit='"m"', low="0.04", high="0.12", default="0.07")

BAD = [
    (parameter() + parameter(), "parameter: parameter 'freq' is declared twice"),
    (parameter(low="3.0", high="1.0") + RISE, "parameter 'freq': freq: low must be < high"),
    (parameter(low="2.0", high="2.0", default="2.0"), "freq: low must be < high"),
    (parameter(default="3.5"), "freq: default = 3.5 is outside [low, high] = [1, 3]"),
    (parameter(low="nan"), "freq: low must be a finite number, got nan"),
    (parameter(default="nan"), "freq: default must be a finite number"),
    (parameter(high="inf"), "freq: high must be a finite number"),
    (parameter(step="0.1"), "parameter 'freq': unknown field 'step'"),
    (parameter(unit=None), "parameter 'freq': needs unit"),
    (parameter(default=None), "parameter 'freq': needs default"),
    (parameter(unit="3"), "freq: unit must be a one-line string"),
    (parameter(low='"one"'), "parameter 'freq': low must be a number, got 'one'"),
    (parameter(name='"foot-rise"'), "name 'foot-rise': use letters, digits and '_'"),
    (parameter(name='"fitness"'), "name 'fitness' is a column of gaitopt export"),
    (parameter(low="0.0", log="true"), "freq: log = true needs low > 0"),
    (parameter(log='"yes"'), "freq: log must be true or false"),
    (parameter(fixed="5.0"), "freq: fixed = 5.0 is not a number inside [low, high]"),
    (parameter(fixed="2.0"), "every parameter is fixed: nothing to search"),
    ('parameters = { set = "P1" }\n' + parameter(), "give either [[configuration.parameter]]"),
    ('start = "hand-tuned"\n' + parameter(), "start must be one of ('defaults', 'random')"),
]
"""(what follows the head of the file, what the one line says)"""


@pytest.mark.parametrize(("body", "message"), BAD, ids=[m for _, m in BAD])
def test_a_bad_declaration_is_one_line_naming_the_file_and_the_field(
    tmp_path, capsys, body, message
):
    path = tmp_path / "mine.toml"
    path.write_text(HEAD + body)
    db = tmp_path / "lab.sqlite"
    for argv in (
        ["robot", "start", "mine", "--config", str(path), "--db", str(db)],
        ["optimize", "--config", str(path), "--db", str(db)],
    ):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1, err
        assert err.startswith(f"gaitopt: error: {path}: configuration 'quintic-walk': "), err
        assert message in err, err
    assert not db.exists()


def test_declared_space_is_in_the_identity_and_the_papers_identities_are_unchanged(tmp_path):
    group = cfg.load_file(write_space(tmp_path / "q.toml"))
    [config] = group.configurations
    assert config.parameter_set == ("freq", "foot_rise", "kp_gain")
    assert config.start == "defaults" and config.n_dims == 3
    names = [p["name"] for p in config.identity()["space"]["parameters"]]
    assert names == ["freq", "foot_rise", "kp_gain", "torso_pitch"]
    for g in cfg.builtin_groups().values():  # a run stored before spaces keeps its identity
        for c in g.configurations:
            assert "space" not in c.identity()
    changed = cfg.parse_group(
        __import__("tomllib").loads(SPACE_TOML.format(trials=6, d_exp=3.0).replace("0.07", "0.08")),
        name="q",
        source="q.toml",
    )
    assert changed.configurations[0].identity_hash() != config.identity_hash()


SUBSET = """
[[configuration]]
name = "subset"
optimizer = { method = "pgrl", preset = "pgrl2" }
budget_trials = 3
trial = { d_exp_m = 0.5 }
protocol = { episodes = 1, top_k = 1, reevals = 1 }

[[configuration.parameter]]
name = "psi"
unit = "Hz"
low = 1.4
high = 2.0
default = 1.6

[[configuration.parameter]]
name = "a_swing"
unit = "rad"
low = 0.05
high = 0.2
default = 0.1

[[configuration.parameter]]
name = "k_r"
unit = "s"
low = 0.01
high = 0.4
default = 0.15
log = true

[[configuration.parameter]]
name = "t_trans"
unit = "s"
low = 0.02
high = 0.3
fixed = 0.1
"""


def _trials(db, run):
    with sqlite3.connect(db) as conn:
        return [
            (json.loads(x), json.loads(p), phase)
            for x, p, phase in conn.execute(
                "SELECT x, params, phase FROM trials WHERE run=? ORDER BY phase DESC, trial_index",
                (run,),
            )
        ]


def test_a_subset_of_the_papers_gait_runs_in_simulation_with_its_own_ranges(tmp_path, capsys):
    path = tmp_path / "subset.toml"
    path.write_text(SUBSET)
    db = tmp_path / "sim.sqlite"
    assert (
        main(["optimize", "--config", str(path), "--db", str(db), "--workers", "1", "--quiet"]) == 0
    )
    out = capsys.readouterr().out
    assert "t_trans" in out and "0.1000" in out
    trials = _trials(db, "subset")
    assert len(trials) == 3
    hand_tuned = gait_params.DEFAULTS.as_dict()
    for x, params, _ in trials:
        # the declared maps: linear for psi and a_swing, logarithmic for k_r; t_trans fixed
        assert len(x) == 3
        assert params["psi"] == pytest.approx(1.4 + x[0] * 0.6)
        assert params["a_swing"] == pytest.approx(0.05 + x[1] * 0.15)
        assert params["k_r"] == pytest.approx(0.01 * (0.4 / 0.01) ** x[2])
        assert params["t_trans"] == 0.1
        for name in set(hand_tuned) - {"psi", "a_swing", "k_r", "t_trans"}:
            assert params[name] == hand_tuned[name]

    experiment = ["experiment", str(path), "--db", str(tmp_path / "e.sqlite"), "--trials", "1"]
    assert main([*experiment, "--workers", "1", "--quiet"]) == 0
    out = capsys.readouterr().out
    run = "subset[budget_trials=1]"
    [row] = [line for line in out.splitlines() if line.startswith(run)]
    assert row.split()[:2] == [run, "1"]  # one re-evaluation summarised
    reevals = [t for t in _trials(tmp_path / "e.sqlite", run) if t[2] == "reeval"]
    assert len(reevals) == 1 and reevals[0][1]["t_trans"] == 0.1

    # the same name with another space is another configuration: refused
    path.write_text(SUBSET.replace("high = 2.0", "high = 2.2"))
    assert main(["optimize", "--config", str(path), "--db", str(db), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "changed: space.parameters.psi.high" in err, err


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            ("low = 1.4", "low = 1.0"),
            "psi: the range [1, 2] leaves the paper's gait range [1.2, 2.4] Hz",
        ),
        (('unit = "Hz"', 'unit = "rpm"'), "psi is in 'Hz' in the paper's gait, declared in 'rpm'"),
        (('name = "psi"', 'name = "freq"'), "freq is not a parameter of the paper's gait"),
    ],
)
def test_the_simulated_robot_refuses_a_space_it_cannot_walk(tmp_path, capsys, change, message):
    path = tmp_path / "subset.toml"
    path.write_text(SUBSET.replace(*change))
    db = tmp_path / "sim.sqlite"
    for argv in (["optimize", "--config", str(path)], ["experiment", str(path)]):
        assert main([*argv, "--db", str(db), "--workers", "1"]) == 2
        err = capsys.readouterr().err
        assert (
            err.count("\n") == 1
            and message in err
            and "run this configuration on your robot" in err
        ), err
    assert not db.exists()
