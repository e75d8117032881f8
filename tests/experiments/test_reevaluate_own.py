"""gaitopt reevaluate --kind own / common: each method's own output, and one rule for all."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import numpy as np
import pytest

from gaitopt.cli import main
from gaitopt.experiments import config as cfg
from gaitopt.experiments import reevaluate, seeds
from gaitopt.experiments.engine import registry_optimizer
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.protocol import shrunken_best
from gaitopt.optim.base import own_recommendation

TOML = """
[defaults]
budget_trials = 60
problem = { name = "cliff", n_dims = 4 }
protocol = { episodes = 2, top_k = 3, reevals = 2 }
start = "hand-tuned"

[[configuration]]
name = "o-pgrl"
optimizer = { method = "pgrl", preset = "pgrl2" }

[[configuration]]
name = "o-pso"
optimizer = { method = "pso", preset = "pso1" }
start = "random"

[[configuration]]
name = "o-random"
optimizer = { method = "random" }
start = "random"

[[configuration]]
name = "o-race"
optimizer = { method = "race-cma" }
"""
RUNS = ("o-pgrl", "o-pso", "o-random", "o-race")
OWN_RULE = ("o-pgrl", "o-pso")  # their own output is not their recommend()


def gaitopt(*argv: str) -> int:
    return main([*argv, "--workers", "1", "--quiet"])


@pytest.fixture(scope="module")
def searched(tmp_path_factory) -> tuple[Path, Path]:
    """A finished experiment of four methods (budget 60, E = 2, R = 2), nothing
    re-evaluated yet; (database, TOML file)."""
    folder = tmp_path_factory.mktemp("own")
    toml = folder / "o.toml"
    toml.write_text(TOML)
    db = folder / "o.sqlite"
    assert gaitopt("experiment", str(toml), "--db", str(db)) == 0
    return db, toml


@pytest.fixture(scope="module")
def reevaluated(searched, tmp_path_factory) -> tuple[Path, str]:
    """A copy of ``searched`` re-evaluated --kind own common at 20 and 60 trials;
    (database, what the dry run before it printed)."""
    import io
    import shutil
    from contextlib import redirect_stdout

    db = tmp_path_factory.mktemp("own-done") / "o.sqlite"
    shutil.copyfile(searched[0], db)
    args = ("reevaluate", "--db", str(db), "--group", str(searched[1]))
    out = io.StringIO()
    with redirect_stdout(out):
        assert gaitopt(*args, "--kind", "own", "common", "--at", "20", "60", "--dry-run") == 0
    assert gaitopt(*args, "--kind", "own", "common", "--at", "20", "60") == 0
    return db, out.getvalue()


def stored_config(db: Path, run: str) -> cfg.Configuration:
    with open_store(db, read_only=True) as store:
        info = next(i for i in store.runs() if i.name == run)
    return cfg.from_identity(info.identity, episodes=info.episodes_planned)


def count_rows(db: Path) -> int:
    with sqlite3.connect(db) as conn:
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master")}
        if "extra_reevals" not in tables:
            return 0
        return conn.execute("SELECT COUNT(*) FROM extra_reevals").fetchone()[0]


def test_own_is_stored_as_own_only_where_it_is_not_the_recommendation(reevaluated):
    db, _ = reevaluated
    with open_store(db, read_only=True) as store:
        for run in RUNS:
            for n in (20, 60):
                own = store.extra_reevals(run, "own", n)
                recommended = store.extra_reevals(run, "recommended", n)
                common = store.extra_reevals(run, "common", n)
                assert len(common) == 2 * 2  # E * R, one vector per episode
                if run in OWN_RULE:
                    assert (len(own), len(recommended)) == (4, 0)
                else:  # their own output is their recommendation: its rows, run once
                    assert (len(own), len(recommended)) == (0, 4)
                # read as own, whichever rows hold it
                got = reevaluate.reevaluated(store, run, "own", n)
                assert [r.fitness for r in got] == [r.fitness for r in own or recommended]


@pytest.mark.parametrize("run", RUNS)
def test_own_at_n_is_the_methods_own_output_replayed_by_hand(reevaluated, run):
    db, _ = reevaluated
    config = stored_config(db, run)
    kind = "own" if run in OWN_RULE else "recommended"
    with open_store(db, read_only=True) as store:
        for episode in range(2):
            trials = store.search_trials(run, episode)
            for n in (20, 60):
                optimizer = registry_optimizer(config, episode)
                told = 0
                while told < n:  # asked as the engine asked, the first n told
                    requests = optimizer.ask(config.budget_trials - told)
                    for index, request in enumerate(requests, start=told):
                        assert np.array_equal(request.x, trials[index].x)
                        if index < n:
                            optimizer.tell(request.id, trials[index].fitness)
                    told = min(n, told + len(requests))
                want = tuple(float(v) for v in own_recommendation(optimizer).x)
                got = {r.x for r in store.extra_reevals(run, kind, n) if r.episode == episode}
                assert got == {want}
                if run == "o-pgrl":  # PGRL's own output is its policy
                    assert want == tuple(optimizer.x_pi) or optimizer._tests_finished()


def test_pgrls_and_psos_own_output_is_not_always_their_archives_best(reevaluated):
    db, _ = reevaluated
    differs = 0
    with open_store(db, read_only=True) as store:
        for run in OWN_RULE:
            config = stored_config(db, run)
            for episode in range(2):
                trials = store.search_trials(run, episode)
                best = store.episode_best(run, episode)[0]
                found = reevaluate.recommendations(config, episode, trials, best, [20, 60])
                own = {
                    r.at_trials: r.x
                    for r in store.extra_reevals(run, "own")
                    if r.episode == episode
                }
                differs += sum(own[n] != found[n].x for n in (20, 60))
    assert differs > 0


@pytest.mark.parametrize("run", RUNS)
def test_common_at_n_is_the_highest_shrunken_mean_of_the_first_n_trials(reevaluated, run):
    db, _ = reevaluated
    with open_store(db, read_only=True) as store:
        for episode in range(2):
            trials = store.search_trials(run, episode)
            for n in (20, 60):
                pick = shrunken_best(t for i, t in trials.items() if i < n)
                rows = [r for r in store.extra_reevals(run, "common", n) if r.episode == episode]
                assert {r.x for r in rows} == {pick.candidate.x}
                assert {r.chosen_mean for r in rows} == {pick.shrunken_mean}
                assert {r.chosen_samples for r in rows} == {pick.candidate.n_samples}


def test_the_new_kinds_have_seeds_of_their_own(reevaluated):
    db, _ = reevaluated
    with open_store(db, read_only=True) as store:
        for run in OWN_RULE:
            own = {r.seed for r in store.extra_reevals(run, "own")}
            common = {r.seed for r in store.extra_reevals(run, "common")}
            assert len(own) == len(store.extra_reevals(run, "own")) and not own & common
    # the kinds before them keep their index, so their stored seeds stay
    assert seeds.EXTRA_KINDS[:2] == ("recommended", "top-k")


def test_the_dry_run_counts_what_then_runs_and_stores_nothing(searched, reevaluated):
    db, printed = reevaluated
    assert count_rows(searched[0]) == 0
    assert "would run 64 trials" in printed and "nothing run (--dry-run)" in printed
    assert count_rows(db) == 64  # 4 runs, own and common, 2 n, E * R = 4 each
    with open_store(searched[0], read_only=True) as store:
        infos = store.runs()
        missing = {
            kind: sum(reevaluate.missing_trials(store, i, kind, [20, 60]) for i in infos)
            for kind in ("own", "common", "recommended", "top-k")
        }
    # top-k: below the budget only (at it, the protocol's own K best)
    assert missing == {"own": 32, "common": 32, "recommended": 32, "top-k": 4 * 2 * 3 * 2}
    with open_store(db, read_only=True) as store:
        infos = store.runs()
        left = {
            kind: sum(reevaluate.missing_trials(store, i, kind, [20, 60]) for i in infos)
            for kind in ("own", "common", "recommended")
        }
    # random search's and race-cma's own output is their recommendation: made by --kind own
    assert left == {"own": 0, "common": 0, "recommended": 16}


def test_running_it_again_runs_nothing(reevaluated, searched, capsys):
    db, _ = reevaluated
    before = count_rows(db)
    capsys.readouterr()
    args = ("reevaluate", "--db", str(db), "--group", str(searched[1]))
    assert gaitopt(*args, "--kind", "own", "common", "--at", "20", "60", "--dry-run") == 0
    assert "would run 0 trials" in capsys.readouterr().out
    assert gaitopt(*args, "--kind", "own", "--at", "20") == 0
    out = capsys.readouterr().out
    assert count_rows(db) == before
    assert " own " in out and " common " not in out  # the table shows the kinds asked for


def test_an_unknown_kind_is_refused(searched, capsys):
    db, toml = searched
    code = gaitopt("reevaluate", "--db", str(db), "--group", str(toml), "--kind", "best")
    assert code == 2 and "--kind" in capsys.readouterr().err
    assert count_rows(db) == 0
