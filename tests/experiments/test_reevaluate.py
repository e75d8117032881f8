"""gaitopt reevaluate: recommendations and earlier budgets re-evaluated after a run."""

from __future__ import annotations

import csv
import json
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from gaitopt.cli import experiment as experiment_cli
from gaitopt.cli import main
from gaitopt.experiments import archive, archive_rows, reevaluate, seeds
from gaitopt.experiments import config as cfg
from gaitopt.experiments.engine import Engine, RunPlan, registry_optimizer
from gaitopt.experiments.executors import SerialExecutor
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.protocol import top_individuals

from .helpers import NoisySphere, Stop, StopAfter, tiny_config, tiny_factory

TOML = """
[defaults]
budget_trials = {budget}
problem = {{ name = "cliff", n_dims = 4 }}
protocol = {{ episodes = 2, top_k = 3, reevals = 2 }}
start = "random"

[[configuration]]
name = "r-pso"
optimizer = {{ method = "pso", preset = "pso2" }}

[[configuration]]
name = "r-random"
optimizer = {{ method = "random" }}

[[configuration]]
name = "r-cma"
optimizer = {{ method = "cmaes" }}

[[configuration]]
name = "r-race"
optimizer = {{ method = "race-cma" }}
start = "hand-tuned"
"""
RUNS = ("r-pso", "r-random", "r-cma", "r-race")


def write_toml(path: Path, budget: int = 60) -> Path:
    path.write_text(TOML.format(budget=budget))
    return path


def gaitopt(*argv: str) -> int:
    return main([*argv, "--workers", "1", "--quiet"])


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> tuple[Path, Path]:
    """A finished experiment of the four configurations (budget 60, E = 2), re-evaluated
    at 20 and 60 trials; (database, TOML file)."""
    folder = tmp_path_factory.mktemp("reevaluate")
    toml = write_toml(folder / "r.toml")
    db = folder / "r.sqlite"
    assert gaitopt("experiment", str(toml), "--db", str(db)) == 0
    assert gaitopt("reevaluate", "--db", str(db), "--group", str(toml), "--at", "20", "60") == 0
    return db, toml


def rows(db: Path, table: str = "extra_reevals") -> list[tuple]:
    """The rows of ``table`` but wall times, workers and time stamps, sorted."""
    conn = sqlite3.connect(db)
    try:
        names = [r[1] for r in conn.execute(f"PRAGMA table_info({table})")]
        kept = [n for n in names if n not in ("duration_s", "worker", "finished_utc")]
        return sorted(conn.execute(f"SELECT {', '.join(kept)} FROM {table}").fetchall(), key=repr)
    finally:
        conn.close()


def copy_without_extras(db: Path, path: Path) -> Path:
    """A copy of the database whose extra re-evaluations are deleted."""
    conn = sqlite3.connect(path)
    source = sqlite3.connect(db)
    source.backup(conn)
    source.close()
    conn.execute("DELETE FROM extra_reevals")
    conn.commit()
    conn.close()
    return path


def stored_config(db: Path, run: str) -> cfg.Configuration:
    with open_store(db, read_only=True) as store:
        info = next(i for i in store.runs() if i.name == run)
    return cfg.from_identity(info.identity, episodes=info.episodes_planned)


def test_every_trial_planned_is_stored_once(finished):
    db, _ = finished
    with open_store(db, read_only=True) as store:
        for run in RUNS:
            extra = store.extra_reevals(run)
            assert len({r.key for r in extra}) == len(extra)
            # per n < budget E*K*R + E*R, at the budget E*R (its K best are the protocol's)
            assert len(store.extra_reevals(run, "top-k", 20)) == 2 * 3 * 2
            assert len(store.extra_reevals(run, "recommended", 20)) == 2 * 2
            assert len(store.extra_reevals(run, "recommended", 60)) == 2 * 2
            assert store.extra_reevals(run, "top-k", 60) == []


@pytest.mark.parametrize("run", RUNS)
def test_the_recommendation_at_the_budget_is_the_stored_best_x(finished, run):
    db, _ = finished
    with open_store(db, read_only=True) as store:
        for episode in range(2):
            best_x = store.episode_best(run, episode)[0]
            got = [r for r in store.extra_reevals(run, "recommended", 60) if r.episode == episode]
            assert len(got) == 2 and {r.repetition for r in got} == {0, 1}
            assert all(list(r.x) == best_x for r in got)


def _by_hand(config: cfg.Configuration, trials: dict, episode: int, n: int) -> np.ndarray:
    """The optimiser of ``episode`` asked as the engine asked it and told the first ``n``
    stored trials, one by one in request order; then its recommendation."""
    optimizer = registry_optimizer(config, episode)
    told = 0
    while told < n:
        requests = optimizer.ask(config.budget_trials - told)
        for index, request in enumerate(requests, start=told):
            assert np.array_equal(request.x, trials[index].x)
            if index < n:
                optimizer.tell(request.id, trials[index].fitness)
        told = min(n, told + len(requests))
    return optimizer.recommend().x


@pytest.mark.parametrize("run", RUNS)
def test_the_recommendation_at_n_is_the_optimiser_replayed_by_hand(finished, run):
    db, _ = finished
    config = stored_config(db, run)
    with open_store(db, read_only=True) as store:
        for episode in range(2):
            trials = store.search_trials(run, episode)
            want = _by_hand(config, trials, episode, 20)
            got = {r.x for r in store.extra_reevals(run, "recommended", 20) if r.episode == episode}
            assert got == {tuple(float(v) for v in want)}


@pytest.mark.parametrize("run", ["r-race", "r-pso"])
def test_a_chosen_recommendation_carries_the_optimisers_own_standard_error(finished, run):
    db, _ = finished
    config = stored_config(db, run)
    with open_store(db, read_only=True) as store:
        trials = store.search_trials(run, 0)
        best_x = store.episode_best(run, 0)[0]
    found = reevaluate.recommendations(config, 0, trials, best_x, [20, 60])
    for n, choice in found.items():
        optimizer = registry_optimizer(config, 0)
        reevaluate.replay(optimizer, trials, budget=60, stop=n, where="here")
        rec = optimizer.recommend()
        if run == "r-race":  # race-cma says how sure it is: its error, as it recommends
            assert choice.std_error == rec.std_error and choice.std_error >= 0
            assert choice.mean == rec.mean_value
        else:  # PSO gives no error (NaN): none stored
            assert np.isnan(rec.std_error) and choice.std_error is None


def test_the_recommendation_at_n_is_a_run_of_n_trials_where_the_asks_ignore_the_budget(
    finished, tmp_path
):
    """A run of budget n from the same seeds recommends what the long run's replay
    stopped at n does, for the optimisers that ask the same vectors whatever the
    budget (checked here on their stored trials; the race of race-cma depends on it,
    so it is not compared)."""
    db, toml = finished
    short = tmp_path / "short.sqlite"
    assert gaitopt("experiment", str(toml), "--db", str(short), "--trials", "20") == 0
    compared = 0
    with open_store(db, read_only=True) as long, open_store(short, read_only=True) as brief:
        for run in RUNS:
            short_run = f"{run}[budget_trials=20]"
            for episode in range(2):
                first = [long.search_trials(run, episode)[i].x for i in range(20)]
                same_asks = [t.x for t in brief.search_trials(short_run, episode).values()]
                if first != same_asks:
                    assert run == "r-race", run
                    continue
                recommended = long.extra_reevals(run, "recommended", 20)
                got = {r.x for r in recommended if r.episode == episode}
                assert got == {tuple(brief.episode_best(short_run, episode)[0])}, run
                compared += 1
    assert compared == 6  # PSO, random search and CMA-ES, both episodes


@pytest.mark.parametrize("run", RUNS)
def test_top_k_at_n_are_the_protocols_best_of_the_first_n_trials(finished, run):
    db, _ = finished
    with open_store(db, read_only=True) as store:
        for episode in range(2):
            trials = store.search_trials(run, episode)
            want = top_individuals(episode, [t for i, t in trials.items() if i < 20], 3)
            got = [r for r in store.extra_reevals(run, "top-k", 20) if r.episode == episode]
            assert {(r.rank, r.x) for r in got} == {(w.rank, w.x) for w in want}
            assert all(r.chosen_mean == want[r.rank].episode_mean for r in got)
        # at the budget: the protocol's own individuals and re-evaluations, not run again
        protocol = reevaluate.reevaluated(store, run, "top-k", 60)
        fitness = store.reeval_fitness(run)
        assert len(protocol) == len(fitness) == 2 * 3 * 2
        individuals = {(i.episode, i.rank): i for i in store.individuals(run)}
        for r in protocol:
            ind = individuals[(r.episode, r.rank)]
            assert r.x == ind.x and r.fitness == fitness[(ind.individual, r.repetition)]


def test_extra_seeds_differ_from_every_search_and_protocol_seed(finished):
    db, _ = finished
    conn = sqlite3.connect(db)
    try:
        old = {r[0] for r in conn.execute("SELECT seed FROM trials")}
        extra = [r[0] for r in conn.execute("SELECT seed FROM extra_reevals")]
    finally:
        conn.close()
    assert len(extra) == len(set(extra)) == 4 * (2 * 3 * 2 + 2 * 2 + 2 * 2)
    assert not old & set(extra)
    config = stored_config(db, "r-pso")
    assert seeds.extra_reeval_seed(0, "r-pso", "recommended", 20, 0, 0, 0) in extra
    assert config.seed == 0
    with pytest.raises(ValueError, match="kind"):
        seeds.extra_reeval_seed(0, "r-pso", "best", 20, 0, 0, 0)


def test_running_it_again_stores_nothing(finished, capsys):
    db, toml = finished
    before = rows(db)
    capsys.readouterr()
    argv = ["reevaluate", "--db", str(db), "--group", str(toml), "--at", "20", "60", "--json"]
    assert gaitopt(*argv) == 0
    table = json.loads(capsys.readouterr().out)["rows"]
    assert rows(db) == before
    assert {(r["run"], r["kind"], r["at_trials"]) for r in table} == {
        (run, kind, n) for run in RUNS for kind in ("recommended", "top-k") for n in (20, 60)
    }
    assert all(r["episodes"] == 2 for r in table)
    counts = {(r["run"], r["kind"], r["at_trials"]): r["summary"]["n"] for r in table}
    assert counts[("r-pso", "top-k", 60)] == counts[("r-pso", "top-k", 20)] == 12
    assert counts[("r-pso", "recommended", 20)] == 4
    # beside the median: the mean of the same values and the falls among them
    with open_store(db, read_only=True) as store:
        top = reevaluate.reevaluated(store, "r-pso", "top-k", 20)
    [row] = [r for r in table if (r["run"], r["kind"], r["at_trials"]) == ("r-pso", "top-k", 20)]
    assert row["mean"] == pytest.approx(np.mean([r.fitness for r in top]))
    assert row["falls"] == sum(r.fell for r in top)


@pytest.mark.parametrize("cut", [1, 23, 61])
def test_interrupted_and_resumed_stores_what_an_uninterrupted_command_does(finished, tmp_path, cut):
    db, toml = finished
    part = copy_without_extras(db, tmp_path / "part.sqlite")
    with open_store(part) as store:
        targets = [reevaluate.target(store, i) for i in store.runs()]
        at = reevaluate.check_at(targets, [20, 60])
        planned = reevaluate.plan(store, targets, at)
        with pytest.raises(Stop):
            reevaluate.Reevaluator(store, StopAfter(cut), targets, at, planned).run()
        assert len(rows(part)) == cut
    argv = ["reevaluate", "--db", str(part), "--group", str(toml), "--at", "20", "60"]
    assert gaitopt(*argv) == 0
    assert rows(part) == rows(db)


def test_export_import_carries_them_and_the_copy_runs_nothing(finished, tmp_path, capsys):
    db, toml = finished
    out = tmp_path / "r.jsonl.xz"
    assert main(["export", "--db", str(db), "--out", str(out)]) == 0
    assert len(archive.read(out).table("extra_reevals").rows) == len(rows(db))
    copy = tmp_path / "fresh" / "copy.sqlite"
    assert main(["import", str(out), "--db", str(copy)]) == 0
    conn = sqlite3.connect(db)
    cursor = conn.execute("SELECT * FROM extra_reevals ORDER BY rowid")
    columns = [d[0] for d in cursor.description]
    original = cursor.fetchall()
    conn.close()
    conn = sqlite3.connect(copy)
    copied = conn.execute("SELECT * FROM extra_reevals ORDER BY rowid").fetchall()
    conn.close()
    assert copied == [archive_rows.as_archived(columns, r) for r in original]  # timings to 0.1 ms
    capsys.readouterr()
    argv = ["reevaluate", "--db", str(copy), "--group", str(toml), "--at", "20", "60"]
    assert main([*argv, "--workers", "1"]) == 0
    assert "resuming: 80 of 80 trials already stored" in capsys.readouterr().err
    assert rows(copy) == rows(db)
    assert main(["import", str(out), "--db", str(copy)]) == 0  # identical: nothing new
    assert rows(copy) == rows(db)
    capsys.readouterr()
    assert main(["status", "--db", str(copy)]) == 0
    assert "extra re-evaluations (gaitopt reevaluate): r-pso 20" in capsys.readouterr().out


def test_an_archive_without_them_stays_as_it_was(tmp_path):
    """A database that never ran reevaluate gets no table, and its archive none."""
    db = tmp_path / "plain.sqlite"
    toml = write_toml(tmp_path / "r.toml", budget=12)
    assert gaitopt("experiment", str(toml), "--db", str(db), "--episodes", "1") == 0
    with open_store(db, read_only=True) as store:
        assert not store.has_extra_reevals() and store.extra_reevals("r-pso") == []
        assert "extra_reevals" not in {t.name for t in archive.collect(store).tables}


def test_a_changed_optimiser_is_refused_and_nothing_is_stored(finished, tmp_path, capsys):
    db, toml = finished
    for change, message in [
        ("UPDATE episodes SET best_x = '[0.5, 0.5, 0.5, 0.5]' WHERE run = 'r-pso'", "best_x"),
        (
            "UPDATE trials SET x = '[0.5, 0.5, 0.5, 0.5]' "
            "WHERE run = 'r-cma' AND phase = 'search' AND trial_index = 7",
            "another vector than the stored trial's",
        ),
    ]:
        changed = tmp_path / "changed.sqlite"
        changed.unlink(missing_ok=True)
        copy_without_extras(db, changed)
        conn = sqlite3.connect(changed)
        conn.execute(change)
        conn.commit()
        conn.close()
        capsys.readouterr()
        argv = ["reevaluate", "--db", str(changed), "--group", str(toml), "--at", "20"]
        assert gaitopt(*argv) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1 and "Traceback" not in err
        assert rows(changed) == []


def test_unfinished_episodes_and_runs_without_a_search_are_left_out(tmp_path, capsys):
    config = tiny_config(budget=24, episodes=2)
    plan = RunPlan("tiny", config, "test", NoisySphere())
    db = tmp_path / "t.sqlite"
    with open_store(db) as store:
        with pytest.raises(Stop):  # batches of 6 in turn: episode 0 done, 18 trials of 1
            Engine(store, StopAfter(42), [plan], optimizer_factory=tiny_factory).run()
        reference = {"optimizer": {"method": "reference"}, "budget_trials": 1}
        store.register_run("ref", "ref", "test", reference, "h", 1)
        infos = {i.name: i for i in store.runs()}
        assert reevaluate.target(store, infos["ref"]) is None
        assert "hand-tuned reference" in reevaluate.left_out(infos["ref"])
    # the tiny optimiser is not in the registry: choose with it through the API
    with open_store(db) as store:
        t = reevaluate.Target(plan, (0,))
        at = reevaluate.check_at([t], [12, 24])
        planned = reevaluate.plan(store, [t], at, factory=tiny_factory)
        assert {(c.kind, c.at_trials) for _, c in planned} == {
            ("recommended", 12),
            ("recommended", 24),
            ("top-k", 12),
        }
        assert reevaluate.Reevaluator(store, SerialExecutor(), [t], at, planned).run() == (
            2 * 2 + 3 * 2
        )
        rec = store.extra_reevals("tiny", "recommended", 12)
        hand = tiny_factory(config, 0)
        trials = store.search_trials("tiny", 0)
        for _ in range(2):  # two batches of 6
            for request in hand.ask(24):
                hand.tell(request.id, trials[request.id].fitness)
        assert rec[0].x == tuple(hand.recommend().x) and rec[0].chosen_samples == 2
        with pytest.raises(reevaluate.ReevaluateError, match=r"give n in \[1, 24\]"):
            reevaluate.check_at([t], [25])


def test_the_command_refuses_bad_requests_in_one_line(finished, tmp_path, capsys):
    db, _ = finished
    cases = [
        (["--run", "r-pso", "--at", "61"], "run 'r-pso' has 60 trials per episode"),
        (["--run", "nope"], "no run called 'nope'"),
        (["--group", "fig3"], "no run of 'fig3'"),
        ([], "--run NAME or --group NAME"),
    ]
    before = rows(db)
    for options, message in cases:
        capsys.readouterr()
        assert gaitopt("reevaluate", "--db", str(db), *options) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1 and "Traceback" not in err, err
    assert rows(db) == before
    empty = tmp_path / "empty.sqlite"
    empty.write_bytes(b"")
    assert gaitopt("reevaluate", "--db", str(empty), "--run", "x") == 2
    assert "empty file (0 bytes), not a gaitopt database" in capsys.readouterr().err
    assert empty.read_bytes() == b""


def test_the_command_leaves_out_unfinished_episodes_with_a_note(tmp_path, capsys):
    toml = write_toml(tmp_path / "r.toml", budget=30)
    db = tmp_path / "part.sqlite"
    assert gaitopt("experiment", str(toml), "--db", str(db), "--episodes", "1") == 0
    overrides = dict.fromkeys(("budget_trials", "top_k", "reevals", "seed"))
    plans = experiment_cli.plans(
        cfg.resolve(str(toml)), search_only=False, overrides={**overrides, "episodes": 2}
    )
    with open_store(db) as store, pytest.raises(Stop):  # episode 2 of r-pso begins
        Engine(store, StopAfter(5), [p for p in plans if p.run == "r-pso"]).run()
    capsys.readouterr()
    assert main(["reevaluate", "--db", str(db), "--run", "r-pso", "--workers", "1"]) == 0
    captured = capsys.readouterr()
    assert "run 'r-pso': episode 2 is not finished; left out" in captured.err
    line = next(x for x in captured.out.splitlines() if "recommended" in x)
    assert line.split()[:5] == ["r-pso", "recommended", "30", "1", "2"]
    with open_store(db, read_only=True) as store:
        assert {r.episode for r in store.extra_reevals("r-pso")} == {0}


def test_the_csv_export_carries_them_after_the_trials(finished, tmp_path):
    db, _ = finished
    out = tmp_path / "t.csv"
    assert main(["export", "--db", str(db), "--out", str(out)]) == 0
    with out.open(newline="") as f:
        exported = list(csv.DictReader(f))
    extra = [r for r in exported if r["phase"] == "extra-reeval"]
    stored = rows(db)
    assert len(extra) == len(stored) > 0
    assert [r["phase"] for r in exported[-len(extra) :]] == ["extra-reeval"] * len(extra)
    conn = sqlite3.connect(db)
    first = conn.execute(
        "SELECT run, kind, at_trials, episode, rank, repetition, seed, fitness, chosen_samples "
        "FROM extra_reevals ORDER BY run, kind, at_trials, episode, rank, repetition LIMIT 1"
    ).fetchone()
    n_trials = conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    conn.close()
    assert len(exported) == n_trials + len(extra)
    row = extra[0]
    run, kind, at_trials, episode, rank, repetition, seed, fitness, samples = first
    assert (row["run"], row["kind"], int(row["at_trials"])) == (run, kind, at_trials)
    # counted from 1, as everything gaitopt shows
    assert (int(row["episode"]), int(row["rank"]), int(row["repetition"])) == (
        episode + 1,
        rank + 1,
        repetition + 1,
    )
    assert (int(row["seed"]), float(row["fitness"]), int(row["chosen_samples"])) == (
        seed,
        fitness,
        samples,
    )
    assert row["trial_index"] == row["individual"] == ""
    search = next(r for r in exported if r["phase"] == "search")
    assert search["kind"] == search["at_trials"] == search["rank"] == ""


def test_no_declared_parameter_may_take_an_export_column(finished, tmp_path):
    """A user's parameter named like a column the export writes (``rank`` of an extra
    re-evaluation, say) would overwrite it: every such column is refused as a name."""
    from gaitopt.experiments.export import rows as export_rows
    from gaitopt.params import PARAMETERS
    from gaitopt.space import RESERVED_NAMES, DeclaredParameter, check_parameter

    db, _ = finished
    with open_store(db, read_only=True) as store:
        columns, data = export_rows(store)
    assert any(r["phase"] == "extra-reeval" for r in data)
    own = set(columns) - {p.name for p in PARAMETERS}
    assert own <= RESERVED_NAMES, own - RESERVED_NAMES
    for name in sorted(own):
        with pytest.raises(ValueError, match="column of gaitopt export"):
            check_parameter(DeclaredParameter(name, "1", 0.0, 1.0, 0.5))


def test_the_parquet_export_types_their_columns(finished, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    db, _ = finished
    out = tmp_path / "t.parquet"
    assert main(["export", "--db", str(db), "--out", str(out)]) == 0
    table = pq.read_table(out)
    phases = table.column("phase").to_pylist()
    assert phases.count("extra-reeval") == len(rows(db))
    assert str(table.schema.field("rank").type) == "int64"
    assert str(table.schema.field("chosen_mean").type) == "double"
    assert str(table.schema.field("kind").type) == "string"


def test_a_fall_in_an_extra_reevaluation_is_read_back_as_one(finished, tmp_path):
    path = tmp_path / "copy.sqlite"
    conn = sqlite3.connect(path)
    source = sqlite3.connect(finished[0])
    source.backup(conn)
    source.close()
    [(rowid, outcome)] = conn.execute(
        "SELECT rowid, outcome FROM extra_reevals WHERE run='r-pso' AND kind='recommended' "
        "AND at_trials=20 ORDER BY rowid LIMIT 1"
    ).fetchall()
    fallen = {**json.loads(outcome), "fell": True}  # as the simulated robot reports it
    conn.execute(
        "UPDATE extra_reevals SET outcome=?, fell=1 WHERE rowid=?", (json.dumps(fallen), rowid)
    )
    conn.commit()
    conn.close()
    with open_store(path, read_only=True) as store:
        rec = reevaluate.reevaluated(store, "r-pso", "recommended", 20)
        untouched = reevaluate.reevaluated(store, "r-pso", "recommended", 60)
    assert sum(r.fell for r in rec) == 1 and rec[0].fell
    assert not any(r.fell for r in untouched)


MIXED_TOML = """
[defaults]
budget_trials = 40
problem = { name = "cliff", n_dims = 3 }
protocol = { episodes = 1, top_k = 2, reevals = 2 }
start = "random"

[[configuration]]
name = "m-long"
optimizer = { method = "random" }

[[configuration]]
name = "m-short"
budget_trials = 20
optimizer = { method = "random" }
"""


def test_a_group_of_two_budgets_takes_each_n_where_it_fits(tmp_path, capsys):
    toml = tmp_path / "m.toml"
    toml.write_text(MIXED_TOML)
    db = tmp_path / "m.sqlite"
    assert gaitopt("experiment", str(toml), "--db", str(db)) == 0
    capsys.readouterr()
    again = ["reevaluate", "--db", str(db), "--group", str(toml), "--workers", "1"]
    assert main([*again, "--at", "20", "40"]) == 0
    err = capsys.readouterr().err
    assert "run 'm-short' has 20 trials per episode: --at 40 left out for it" in err
    with open_store(db, read_only=True) as store:
        short = {(r.kind, r.at_trials) for r in store.extra_reevals("m-short")}
        long = {(r.kind, r.at_trials) for r in store.extra_reevals("m-long")}
    assert short == {("recommended", 20)}  # its K best at 20 are the protocol's own
    assert long == {("recommended", 20), ("top-k", 20), ("recommended", 40)}
    before = rows(db)
    assert main([*again, "--at", "41"]) == 2  # above every run's budget
    err = capsys.readouterr().err
    assert "above every run's budget" in err and "Traceback" not in err
    assert main(["reevaluate", "--db", str(db), "--run", "m-short", "--at", "40"]) == 2
    assert "run 'm-short' has 20 trials per episode; give n in [1, 20]" in capsys.readouterr().err
    assert rows(db) == before
