"""The scripts' own logic (not their timings): bench/optimizers_synthetic.py,
bench/tbpsa_recipe.py, bench/race_cma_reach.py, bench/wall_contact.py and the study's
shell helpers (scripts/study-lib.sh)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.repo_scripts import ROOT, load_script


def _synthetic_bench():
    return load_script("bench/optimizers_synthetic.py")


def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_the_calibration_cell_counts_seeds_inside_the_95_percent_interval():
    cell = _synthetic_bench().calibration_cell

    def run(mean, truth, se):
        return {"mean_value": mean, "best_value": truth, "std_error": se}

    # z = +1 (inside), +5 (outside), -1.5 (inside): 2 of 3, median z +1
    runs = [run(1.0, 0.9, 0.1), run(1.5, 1.0, 0.1), run(0.85, 1.0, 0.1)]
    assert cell(runs) == "2/3, z +1.00"
    assert cell([run(-7.0, -7.0, 1e-17), run(2.0, 2.0 + 1e-12, 0.0)]) == "exact"
    assert cell([run(1.2, 1.0, 0.0)]) == "0/1, z +inf"  # sure, and wrong
    assert cell([run(1.2, 1.0, None)]) == "-"  # no error given (every method but race-cma)


def test_a_cell_with_fewer_seeds_than_the_table_says_how_many():
    table = _synthetic_bench().format_table

    def run(problem, seed, value):
        return {
            "config": "gp",
            "problem": problem,
            "seed": seed,
            "best_value": value,
            "seconds": 1.0,
            "start_value": 0.0,
            "trials": 1000,
            "dim": 8,
        }

    records = [run("sphere", s, -float(s)) for s in range(4)] + [run("cliff", 0, 1.0)]
    row = table(records).splitlines()[-1]
    sphere, cliff = [c.strip() for c in row.strip("|").split("|")][1:3]
    assert sphere == "-1.5 [-2.25, -0.75]"  # all four seeds: nothing added
    assert cliff == "1 [1, 1] (1 of 4 seeds)"


def test_the_table_of_a_bench_with_standard_errors_says_how_sure_it_was(tmp_path, capsys):
    bench = _synthetic_bench()
    out = tmp_path / "race.jsonl"
    argv = ["--configs", "race-cma", "random", "--problems", "cliff", "sphere"]
    assert bench.main([*argv, "--trials", "60", "--seeds", "3", "--out", str(out)]) == 0
    capsys.readouterr()
    assert bench.main(["--table", str(out)]) == 0
    text = capsys.readouterr().out
    head, table = text.split("Noise-free value within the estimate +- 1.96 standard errors")
    rows = [
        [c.strip() for c in line.strip("|").split("|")]
        for line in table.splitlines()
        if line.startswith("| ")
    ]
    assert [r[0] for r in rows] == ["configuration", "race-cma"]  # random gives no error
    assert rows[0][1:] == ["cliff", "sphere"]
    cliff, sphere = rows[1][1:]
    assert cliff.split(",")[0] in {f"{k}/3" for k in range(4)} and " z " in cliff
    assert sphere == "exact"  # noise-free: the estimate is the value
    assert "Estimate minus noise-free value" in head


def test_a_stopped_synthetic_bench_resumes_from_its_out_file(tmp_path, capsys):
    bench = _synthetic_bench()
    out = tmp_path / "b.jsonl"
    common = ["--configs", "random", "--problems", "sphere", "--trials", "20", "--out", str(out)]
    assert bench.main([*common, "--seeds", "2"]) == 0
    first = _records(out)
    assert [r["seed"] for r in first] == [0, 1]
    out.write_text(out.read_text() + json.dumps(first[0])[:40])  # stopped mid-line
    capsys.readouterr()
    assert bench.main([*common, "--seeds", "3"]) == 0  # runs seed 2 only
    again = _records(out)
    assert [r["seed"] for r in again] == [0, 1, 2]
    assert again[:2] == first
    fresh = tmp_path / "fresh.jsonl"
    assert bench.main([*common[:-1], str(fresh), "--seeds", "3"]) == 0
    assert [r["best_value"] for r in _records(fresh)] == [r["best_value"] for r in again]
    # the table printed on resume counts the runs read back too
    assert "| random |" in capsys.readouterr().out


def _study_lib(tmp_path: Path, mujoco: str, command: str) -> subprocess.CompletedProcess:
    """Run ``command`` in bash after sourcing scripts/study-lib.sh, with a stand-in
    gaitopt that reports ``mujoco`` and logs what it is asked to do."""
    fake = tmp_path / "gaitopt"
    fake.write_text(
        "#!/usr/bin/env bash\n"
        f'if [ "$1" = --version ]; then echo "gaitopt 0.1.0 (mujoco {mujoco}, numpy 2)"; '
        f'else echo "$*" >> {tmp_path / "calls"}; fi\n'
    )
    fake.chmod(0o755)
    return subprocess.run(
        ["bash", "-c", f"source scripts/study-lib.sh && {command}"],
        cwd=ROOT,
        env={**os.environ, "GAITOPT": str(fake)},
        capture_output=True,
        text=True,
    )


def test_the_study_scripts_refuse_another_mujoco_than_the_pinned_one(tmp_path):
    pinned = next(
        line.split("==")[1]
        for line in (ROOT / "constraints.txt").read_text().splitlines()
        if line.startswith("mujoco==")
    )
    assert _study_lib(tmp_path, pinned, "require_pinned_mujoco").returncode == 0
    other = _study_lib(tmp_path, "3.9.9", "require_pinned_mujoco")
    assert other.returncode == 2
    assert f"MuJoCo 3.9.9 is installed, the study's runs were made with {pinned}" in other.stderr


def test_a_missing_study_database_is_filled_from_every_committed_archive(tmp_path):
    db = tmp_path / "runs" / "study.sqlite"
    assert _study_lib(tmp_path, "0", f"restore_db {db}").returncode == 0
    archives = sorted((ROOT / "docs" / "data" / "study").glob("*.jsonl.xz"))
    assert archives, "no committed study archives"
    calls = (tmp_path / "calls").read_text().splitlines()
    assert calls == [f"import docs/data/study/{a.name} --db {db}" for a in archives]
    db.write_text("")  # a database that exists is left alone
    assert _study_lib(tmp_path, "0", f"restore_db {db}").returncode == 0
    assert (tmp_path / "calls").read_text().splitlines() == calls


def test_a_failing_import_stops_the_restore(tmp_path):
    db = tmp_path / "study.sqlite"
    fake = _study_lib(tmp_path, "0", "true")  # writes the stand-in
    assert fake.returncode == 0
    gaitopt = tmp_path / "gaitopt"
    gaitopt.write_text(gaitopt.read_text().replace("else echo", "else exit 3; echo"))
    failed = subprocess.run(
        ["bash", "-c", f"set -e; source scripts/study-lib.sh; restore_db {db}; echo went-on"],
        cwd=ROOT,
        env={**os.environ, "GAITOPT": str(gaitopt)},
        capture_output=True,
        text=True,
    )
    assert failed.returncode != 0 and "went-on" not in failed.stdout


def test_two_shards_split_the_runs_and_skip_what_either_file_holds(tmp_path, capsys):
    bench = _synthetic_bench()
    a, b, whole = (tmp_path / f"{n}.jsonl" for n in ("a", "b", "whole"))
    common = ["--configs", "random", "--problems", "sphere", "plateau", "--trials", "20"]
    assert bench.main([*common, "--seeds", "3", "--out", str(whole)]) == 0
    # an earlier split put seed 1 of sphere into b, whose shard now runs the odd runs
    b.write_text(json.dumps(_records(whole)[1]) + "\n")
    for i, (out, other) in enumerate(((a, b), (b, a))):
        args = [*common, "--seeds", "3", "--shard", f"{i}/2", "--out", str(out)]
        assert bench.main([*args, "--skip", str(other)]) == 0
    got = {(r["problem"], r["seed"]): r for f in (a, b) for r in _records(f)}
    # runs 0..5 = sphere 0, 1, 2, plateau 0, 1, 2: shard 0 takes runs 0, 2, 4
    assert [(r["problem"], r["seed"]) for r in _records(a)] == [
        ("sphere", 0),
        ("sphere", 2),
        ("plateau", 1),
    ]
    assert len(_records(a)) + len(_records(b)) == 6 == len(got)  # each run once
    assert {k: r["best_value"] for k, r in got.items()} == {
        (r["problem"], r["seed"]): r["best_value"] for r in _records(whole)
    }


def test_a_skipped_file_is_read_but_never_repaired(tmp_path, capsys):
    bench = _synthetic_bench()
    other = tmp_path / "other.jsonl"
    common = ["--configs", "random", "--problems", "sphere", "--trials", "20", "--seeds", "2"]
    assert bench.main([*common, "--out", str(other)]) == 0
    cut = other.read_text() + '{"config": "rand'  # the other process mid-write
    other.write_text(cut)
    mine = tmp_path / "mine.jsonl"
    assert bench.main([*common, "--out", str(mine), "--skip", str(other)]) == 0
    assert other.read_text() == cut and not mine.read_text()  # nothing left to run


def test_a_bad_shard_is_a_usage_error(capsys):
    bench = _synthetic_bench()
    for bad in ("2/2", "x", "1/0", "-1/2"):
        try:
            bench.main(["--shard", bad])
        except SystemExit as stop:
            assert stop.code == 2
        else:
            raise AssertionError(f"--shard {bad} was accepted")
    assert "expected" in capsys.readouterr().err


def test_several_dimensions_run_in_one_bench_and_get_a_table_each(tmp_path, capsys):
    import lzma

    bench = _synthetic_bench()
    out = tmp_path / "dims.jsonl"
    argv = ["--configs", "random", "--problems", "sphere", "--trials", "20", "--seeds", "2"]
    assert bench.main([*argv, "--dim", "2", "3", "--out", str(out)]) == 0
    assert [(r["dim"], r["seed"], len(r["best_x"])) for r in _records(out)] == [
        (2, 0, 2),
        (2, 1, 2),
        (3, 0, 3),
        (3, 1, 3),
    ]
    # one dimension alone gives the same runs as in the bench of two
    alone = tmp_path / "alone.jsonl"
    assert bench.main([*argv, "--dim", "3", "--out", str(alone)]) == 0
    assert [r["best_value"] for r in _records(alone)] == [
        r["best_value"] for r in _records(out)[2:]
    ]
    packed = tmp_path / "dims.jsonl.xz"
    packed.write_bytes(lzma.compress(out.read_bytes()))
    capsys.readouterr()
    assert bench.main(["--table", str(packed)]) == 0
    heads = [line for line in capsys.readouterr().out.splitlines() if line.startswith("N = ")]
    assert [h.split(",")[0] for h in heads] == ["N = 2", "N = 3"]


def _run(config, problem, value, seed=0):
    return {
        "config": config,
        "problem": problem,
        "best_value": float(value),
        "seed": seed,
        "trials": 200,
        "dim": 4,
    }


def test_the_versus_row_tests_against_the_peer_of_highest_median():
    bench = _synthetic_bench()
    records = (
        [_run("mine", "p", 10 + i + 0.1) for i in range(10)]
        + [_run("weak", "p", i) for i in range(10)]
        + [_run("strong", "p", 5 + i + 0.2) for i in range(10)]
    )
    problem, start, mine, best, p_beats, p, verdict = bench.versus_row(records, "mine", None, "p")
    assert start == "-"  # the records give none
    assert best == "strong 9.7"  # not "weak": the peer of highest median
    # mine beats strong in all pairs but those with strong's 5 highest above mine's lowest
    assert p_beats == f"{1 - 15 / 100:.2f}" and p.endswith("(exact)") and verdict == "ahead"
    # told to compare with the weak one only
    assert bench.versus_row(records, "mine", ["weak"], "p")[3] == "weak 4.5"
    # a tie in the values: the normal approximation; and the other way round
    behind = [_run("mine", "q", 1.0) for _ in range(10)] + [
        _run("weak", "q", 2.0 + i) for i in range(10)
    ]
    row = bench.versus_row(behind, "mine", None, "q")
    assert row[5].endswith("(normal)") and row[6] == "behind"
    level = [_run("mine", "r", i) for i in range(5)] + [
        _run("weak", "r", i + 0.5) for i in range(5)
    ]
    assert bench.versus_row(level, "mine", None, "r")[6] == "level"
    assert bench.versus_row(level, "mine", ["nobody"], "r") is None
    at_8 = [{**r, "dim": 8} for r in records]
    table = bench.format_versus_table(records + behind + at_8, "mine")
    rows = [line.split(" | ")[:3] for line in table.splitlines()[2:]]
    assert rows == [["| 200", "4", "p"], ["| 200", "4", "q"], ["| 200", "8", "p"]]


def test_bad_dimensions_and_unknown_versus_names_are_usage_errors(tmp_path, capsys):
    bench = _synthetic_bench()
    for bad in ("0", "x"):
        try:
            bench.main(["--dim", bad])
        except SystemExit as stop:
            assert stop.code == 2
        else:
            raise AssertionError(f"--dim {bad} was accepted")
    assert "expected an integer >= 1" in capsys.readouterr().err
    out = tmp_path / "r.jsonl"
    argv = ["--configs", "random", "--problems", "sphere", "--trials", "20", "--seeds", "1"]
    assert bench.main([*argv, "--out", str(out)]) == 0
    capsys.readouterr()
    assert bench.main(["--table", str(out), "--versus", "race-cma"]) == 2
    assert "race-cma: no runs of it" in capsys.readouterr().err
    assert bench.main(["--table", str(out), "--versus", "random", "--peers", "cmaes"]) == 2
    assert "cmaes: no runs of it" in capsys.readouterr().err
    assert bench.main(["--table", str(tmp_path / "missing.jsonl")]) == 2
    # names and settings are checked before the first run (settings' values are JSON)
    assert bench.main(["--configs", "race-cma:race-cma3,fall_below=None"]) == 2
    assert "--configs race-cma:race-cma3,fall_below=None: fall_below must be" in (
        capsys.readouterr().err
    )
    assert bench.main(["--configs", "no-such-method", "--problems", "sphere"]) == 2
    assert "--configs no-such-method: " in capsys.readouterr().err
    assert bench.main(["--problems", "no-such-problem"]) == 2
    assert "--problems no-such-problem: unknown problem" in capsys.readouterr().err


def test_the_held_out_problems_run_only_when_named(tmp_path, capsys):
    from gaitopt.optim.problems import HELD_OUT, held_out_names, problem_names

    bench = _synthetic_bench()
    out = tmp_path / "default.jsonl"
    assert (
        bench.main(["--configs", "random", "--trials", "6", "--seeds", "1", "--out", str(out)]) == 0
    )
    ran = [r["problem"] for r in _records(out)]
    held_out = set(held_out_names())
    assert ran == [p for p in problem_names() if p not in held_out] and HELD_OUT
    assert not held_out & set(ran)
    named = tmp_path / "named.jsonl"
    argv = ["--configs", "random", "--trials", "6", "--seeds", "1", "--out", str(named)]
    assert bench.main([*argv, "--problems", *HELD_OUT]) == 0
    assert [r["problem"] for r in _records(named)] == list(HELD_OUT)


def test_the_tbpsa_recipe_walks_whole_generations_and_replays_from_its_seed():
    recipe_bench = load_script("bench/tbpsa_recipe.py")
    from gaitopt.optim.problems import make_problem

    class Counting:
        def __init__(self, prob):
            self.prob, self.calls = prob, 0
            self.n_dims, self.x_init, self.value = prob.n_dims, prob.x_init, prob.value

        def __call__(self, x, rng):
            assert np.all((0.0 <= x) & (x <= 1.0))  # reflected into the box
            self.calls += 1
            return self.prob(x, rng)

    sphere = make_problem("sphere", 4)
    for name, recipe in recipe_bench.RECIPES.items():
        counting = Counting(sphere)
        value = recipe_bench.run_recipe(recipe, counting, trials=50, seed=3)
        lam = max(4, round(recipe.popsize_per_dim * 4))
        assert counting.calls == 50 // lam * lam, name  # whole generations, within budget
        assert value == recipe_bench.run_recipe(recipe, sphere, trials=50, seed=3), name
        assert value > sphere.value(sphere.x_init), name  # a noise-free bowl: it climbs
    tbpsa_like = recipe_bench.RECIPES["tbpsa-like"]
    runs = [recipe_bench.run_recipe(tbpsa_like, sphere, trials=50, seed=s) for s in (3, 4)]
    assert runs[0] != runs[1]  # the seed draws the search's own steps


def test_the_reach_bench_places_a_vector_along_and_beside_the_speed_direction():
    reach_bench = load_script("bench/race_cma_reach.py")
    from gaitopt.optim.problems import make_problem

    prob = make_problem("cliff-far", 8)
    d = prob.direction
    across = np.zeros(8)
    across[0] = 1.0
    across -= (across @ d) * d  # at right angles to d
    across /= np.linalg.norm(across)
    along, beside = reach_bench.placement(prob, prob.x_init + 0.3 * d + 0.1 * across)
    assert along == pytest.approx(0.3) and beside == pytest.approx(0.1)
    assert reach_bench.placement(make_problem("sphere", 4), np.full(4, 0.5)) is None


def test_the_reach_bench_recommends_what_the_table_does_and_never_beats_its_best_tracked():
    reach_bench = load_script("bench/race_cma_reach.py")
    from gaitopt.optim.evaluate import optimize_problem
    from gaitopt.optim.problems import make_problem

    prob = make_problem("cliff-stumbles", 4)
    for seed in (0, 1, 2):
        reach = reach_bench.race_cma_reach(prob, "race-cma5", trials=60, seed=seed)
        table = optimize_problem(
            "cliff-stumbles", n_dims=4, method="race-cma", preset="race-cma5", trials=60, seed=seed
        )
        assert reach.recommended == pytest.approx(table["best_value"])  # the same run
        # the recommendation is one of the tracked vectors: never above the best of them
        assert reach.recommended <= reach.best_tracked + 1e-12
        assert reach.mean_at_race == pytest.approx(prob.value(reach.mean_at_race_x))
        assert not np.allclose(reach.mean_at_race_x, prob.x_init)  # the search moved


@pytest.mark.parametrize(
    ("script", "unknown", "said", "bad_n", "n_said"),
    [
        ("bench/tbpsa_recipe.py", "no-such:8", "unknown problem 'no-such'", "cliff:1", "N >= 2"),
        (
            "bench/race_cma_reach.py",
            "cliff-fa:8",
            "unknown problem 'cliff-fa' (did you mean 'cliff-far'?)",
            "cliff:x",
            "give NAME:N with N >= 1",
        ),
    ],
)
def test_the_bench_scripts_refuse_an_unknown_problem_and_a_bad_n(
    script, unknown, said, bad_n, n_said, capsys
):
    bench = load_script(script)
    with pytest.raises(SystemExit) as stop:
        bench.main(["--problems", unknown])
    assert stop.value.code == 2
    assert said in capsys.readouterr().err
    with pytest.raises(SystemExit):
        bench.main(["--problems", bad_n])
    assert n_said in capsys.readouterr().err


def test_the_wall_contact_bench_measures_the_distance_to_the_nearest_wall():
    wall_bench = load_script("bench/wall_contact.py")
    xs = np.array([[0.5, 0.5], [0.01, 0.7], [0.4, 0.97], [0.0, 1.0]])
    np.testing.assert_allclose(wall_bench.wall_distance(xs), [0.5, 0.01, 0.03, 0.0])


def test_the_wall_contact_bench_reads_every_search_trial_and_episode_of_an_archive(capsys):
    wall_bench = load_script("bench/wall_contact.py")
    from gaitopt.experiments.archive import read

    path = ROOT / "docs/data/study/successor-wide.jsonl.xz"
    summary = read(path).header["summary"]["wide-race-cma5"]
    assert wall_bench.main([str(path)]) == 0
    row = [line for line in capsys.readouterr().out.splitlines() if "wide-race-cma5" in line]
    cells = [c.strip() for c in row[0].strip("|").split("|")]
    assert int(cells[1]) == summary["search_trials"]  # re-evaluations left out
    assert int(cells[3]) == summary["episodes_done"]


def test_the_wall_contact_bench_refuses_a_missing_archive_and_a_bad_margin(tmp_path, capsys):
    wall_bench = load_script("bench/wall_contact.py")
    assert wall_bench.main([str(tmp_path / "none.jsonl.xz")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert wall_bench.main([str(tmp_path / "none.jsonl.xz"), "--near", "0.7"]) == 2
    assert "--near must lie in (0, 0.5)" in capsys.readouterr().err


def test_the_wall_contact_bench_reads_synthetic_records_per_configuration(tmp_path, capsys):
    wall_bench = load_script("bench/wall_contact.py")
    path = tmp_path / "runs.jsonl"
    rows = [
        ("a", "cliff-wall", 4, [0.0, 0.5, 0.5, 0.5]),
        ("a", "cliff-wall", 4, [0.5, 0.02, 0.5, 0.5]),
        ("a", "cliff-wall", 4, [0.5, 0.5, 0.96, 0.5]),
        ("b", "cliff-wall", 4, [0.3, 0.5, 0.5, 0.5]),
        ("a", "cliff-wall", 8, [0.5] * 8),  # another dimension: left out
        ("a", "cliff", 4, [0.5] * 4),  # another problem: left out
    ]
    path.write_text(
        "".join(
            json.dumps({"config": c, "problem": p, "dim": n, "trials": 200, "best_x": x}) + "\n"
            for c, p, n, x in rows
        )
    )
    assert wall_bench.main([str(path), "--problem", "cliff-wall:4"]) == 0
    out = capsys.readouterr().out
    assert "| a | 200 | 3 | 0.0200, 0.0000 |" in out
    assert "| b | 200 | 1 | 0.3000, 0.3000 |" in out
    assert wall_bench.main([str(path), "--problem", "nope:4"]) == 2
    assert "unknown problem 'nope'" in capsys.readouterr().err
