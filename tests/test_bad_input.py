"""Bad input to every subcommand: exit code 2, one line on stderr, every file unchanged.

One sweep over a table of malformed command lines, run through the real command
line in a subprocess each (``tests/cli_fork_runner.py`` forks one per case from a
process that imported gaitopt once). Every case starts in a fresh copy of one
folder holding two gaitopt databases (a finished synthetic experiment; a robot run
with a trial pending), damaged copies of them (pages, a renamed column), an empty
file, a text file, TOML files and tracks; afterwards every file there must be
byte-identical and no file may have appeared or gone (the ``.lock`` file beside a
database, runtime state holding a pid, is compared by name only).

The table has two parts:

- built from the parser itself: every option of every subcommand that takes a
  number gets non-numbers, NaN, infinities and 1e300 / 10^20; so a new option or
  subcommand is in the sweep without a line here (:data:`MINIMAL` must name the
  least a new subcommand needs, the test says so);
- explicit cases, one per kind of failure issue 13 found, for every subcommand
  that takes the input: damaged and non-database files, outputs that cannot be
  written, TOML values out of range, robot records that contradict the run, bad
  tracks, negative seeds.

Cases must be refused before anything simulates, so the sweep takes seconds.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from gaitopt.cli import build_parser
from gaitopt.cli import main as gaitopt

RUNNER = Path(__file__).with_name("cli_fork_runner.py")

SYNTHETIC_TOML = """
[[configuration]]
name = "syn"
budget_trials = 6
problem = { name = "cliff", n_dims = 4 }
protocol = { episodes = 1, top_k = 1, reevals = 1 }
optimizer = { method = "pgrl", preset = "pgrl2" }
"""

ROBOT_TOML = """
[[configuration]]
name = "walker"
budget_trials = 4
optimizer = {{ method = "pgrl", preset = "pgrl2" }}
protocol = {{ episodes = 1, top_k = 1, reevals = 1 }}
trial = {{ {trial} }}
"""

TOMLS = {
    "nan.toml": ROBOT_TOML.format(trial="d_exp_m = nan"),
    "inf.toml": ROBOT_TOML.format(trial="d_exp_m = inf"),
    "far.toml": ROBOT_TOML.format(trial="d_exp_m = 1e300"),
    "zero_time.toml": ROBOT_TOML.format(trial="time_limit_s = 0"),
    "huge_time.toml": ROBOT_TOML.format(trial="time_limit_s = 1e12"),
    "nan_time.toml": ROBOT_TOML.format(trial="time_limit_s = nan"),
    "huge_budget.toml": ROBOT_TOML.format(trial="d_exp_m = 1.0").replace(
        "budget_trials = 4", "budget_trials = 100000000000000000000"
    ),
}

TRACKS = {
    "no_y.csv": "t,x\n0,0\n1,0.1\n",
    "time_header.csv": "time,x,y\n0,0,0\n1,0.1,0\n",
    "far.csv": "t,x,y\n0,0,0\n1,0.1,0\n2,0.3,0.02\n3,0.2,0\n2.5,0.1,0\n",
    "twice.csv": "t,t,x,y\n0,0,0,0\n1,1,0.1,0\n",
}

FIXED_TOML = """
[[configuration]]
name = "mine"
optimizer = { method = "pgrl", preset = "pgrl2" }
budget_trials = 4
start = "defaults"

[[configuration.parameter]]
name = "freq"
unit = "Hz"
low = 1.0
high = 3.0
default = 1.6

[[configuration.parameter]]
name = "lean"
unit = "rad"
low = 0.0
high = 0.3
fixed = 0.5
"""

# The least each subcommand needs to get past its required arguments; the auto
# cases add one bad option to it. Paths are relative to the case's folder.
MINIMAL: dict[tuple[str, ...], list[str]] = {
    ("walk",): [],
    ("ablation",): [],
    ("stress",): ["--db", "good.sqlite"],
    ("params",): [],
    ("bench",): ["--quick"],
    ("optimize",): ["--db", "good.sqlite"],
    ("experiment",): ["syn.toml", "--db", "good.sqlite"],
    ("status",): ["--db", "good.sqlite"],
    ("export",): ["--db", "good.sqlite", "--out", "x.csv"],
    ("import",): ["notes.txt", "--db", "good.sqlite"],
    ("reevaluate",): ["--db", "good.sqlite", "--run", "syn"],
    ("configs",): [],
    ("report",): ["--db", "good.sqlite", "--out", "rep", "--no-video"],
    ("findings",): ["--db", "good.sqlite"],
    ("robot", "start"): ["r", "--db", "robot.sqlite"],
    ("robot", "next"): ["r", "--db", "robot.sqlite"],
    ("robot", "record"): ["r", "--db", "robot.sqlite", "--distance", "0.1", "--time", "3"],
    ("robot", "discard"): ["r", "--db", "robot.sqlite", "--why", "typo"],
    ("robot", "void"): ["r", "--db", "robot.sqlite", "--trial", "1", "--why", "typo"],
    ("robot", "status"): ["r", "--db", "robot.sqlite", "--no-plot"],
    ("robot", "run"): ["r", "--db", "robot.sqlite", "--driver", "sim"],
    ("robot", "serve"): ["r", "--db", "robot.sqlite"],
    ("robot-check",): ["robot.toml"],
}

BAD_NUMBERS = ("abc", "nan", "inf", "1e300", "-1e300", "100000000000000000000")

DB_COMMANDS = {
    # every command that takes --db, as it would run on a good database
    "status": ["status"],
    "export": ["export", "--out", "x.csv"],
    "report": ["report", "--out", "rep", "--no-video"],
    "findings": ["findings"],
    "walk --run": ["walk", "--run", "syn"],
    "experiment": ["experiment", "syn.toml", "--workers", "1"],
    "reevaluate": ["reevaluate", "--run", "syn", "--workers", "1"],
    "experiment --dry-run": ["experiment", "syn.toml", "--dry-run"],
    "optimize": ["optimize", "--config", "syn.toml", "--workers", "1"],
    "robot start": ["robot", "start", "r", "--trials", "4", "--d-exp", "0.5"],
    "robot next": ["robot", "next", "r"],
    "robot record": ["robot", "record", "r", "--distance", "0.1", "--time", "3"],
    "robot discard": ["robot", "discard", "r", "--why", "typo"],
    "robot void": ["robot", "void", "r", "--trial", "1", "--why", "typo"],
    "robot status": ["robot", "status", "r"],
    "robot run": ["robot", "run", "r", "--driver", "sim"],
    "robot serve": ["robot", "serve", "r", "--port", "0"],
}

BAD_DATABASES = {
    "corrupt.sqlite": "damaged database",
    "renamed.sqlite": "damaged database (table trials: no column fitness",
    "empty.sqlite": "empty file (0 bytes), not a gaitopt database",
    "text.sqlite": "not an SQLite database",
    "/dev/null": "not a regular file",
    "adir.json": "not a regular file",
}

EXPLICIT: list[tuple[str, list[str], str]] = [
    # an archive to import that is none, or missing; an archive export to a bad name
    ("import a text file", ["import", "notes.txt", "--db", "good.sqlite"], "notes.txt"),
    ("import a missing file", ["import", "none.jsonl.xz", "--db", "good.sqlite"], "no such"),
    ("import into a damaged db", ["import", "notes.txt", "--db", "corrupt.sqlite"], ""),
    (
        "archive to a csv name",
        ["export", "--db", "good.sqlite", "--out", "x.csv", "--format", "archive"],
        "--out",
    ),
    # negative seeds (were tracebacks)
    ("walk seed", ["walk", "--seed", "-1"], "--seed"),
    ("ablation first seed", ["ablation", "--first-seed", "-1"], "--first-seed"),
    ("optimize problem seed", ["optimize", "--problem", "cliff", "--seed", "-1"], "--seed"),
    ("experiment seed", ["experiment", "syn.toml", "--seed", "-1"], "--seed"),
    ("robot start seed", ["robot", "start", "r2", "--seed", "-1"], "--seed"),
    # outputs
    ("video suffix", ["walk", "--video", "out.avi"], "must be .mp4"),
    ("video empty name", ["walk", "--video", ""], "give a file name"),
    ("video no folder", ["walk", "--video", "nodir/out.mp4"], "does not exist"),
    ("video over a db", ["walk", "--video", "adir.json"], "must be .mp4"),
    ("export no folder", ["export", "--db", "good.sqlite", "--out", "nodir/x.csv"], "does not"),
    ("export suffix", ["export", "--db", "good.sqlite", "--out", "x.txt"], "cannot tell"),
    (
        "export over the db",
        ["export", "--db", "good.sqlite", "--out", "good.sqlite", "--format", "csv"],
        "must be .csv",
    ),
    (
        "export over a db named .csv",
        ["export", "--db", "good.sqlite", "--out", "db.csv"],
        "is a database",
    ),
    (
        "export onto a folder",
        ["export", "--db", "good.sqlite", "--out", "dir.csv"],
        "not a regular",
    ),
    ("report over a file", ["report", "--db", "good.sqlite", "--out", "afile"], "not a folder"),
    ("report no folder", ["report", "--db", "good.sqlite", "--out", "nodir/rep"], "does not"),
    (
        "robot status plot folder",
        ["robot", "status", "r", "--db", "robot.sqlite", "--plot", "nodir/p.png"],
        "does not exist",
    ),
    (
        "robot status plot suffix",
        ["robot", "status", "r", "--db", "robot.sqlite", "--plot", "p.jpg"],
        "must be .png",
    ),
    (
        "robot next out folder",
        ["robot", "next", "r", "--db", "robot.sqlite", "--out", "adir.json"],
        "not a regular file",
    ),
    (
        "robot next out no folder",
        ["robot", "next", "r", "--db", "robot.sqlite", "--out", "nodir/n.json"],
        "does not exist",
    ),
    (
        "robot next out suffix",
        ["robot", "next", "r", "--db", "robot.sqlite", "--out", "next.txt"],
        "must be .json",
    ),
    # TOML numbers out of range, command line and dry run alike
    ("toml d_exp nan", ["experiment", "nan.toml", "--dry-run"], "trial.d_exp_m must be a finite"),
    ("toml d_exp inf", ["optimize", "--config", "inf.toml"], "trial.d_exp_m must be a finite"),
    ("toml d_exp huge", ["experiment", "far.toml"], "trial.d_exp_m must be in (0, 100] m"),
    ("toml time 0", ["optimize", "--config", "zero_time.toml"], "time_limit_s must be in (0"),
    ("toml time 1e12", ["experiment", "huge_time.toml", "--dry-run"], "time_limit_s must be in"),
    ("toml time nan", ["experiment", "nan_time.toml"], "time_limit_s must be a finite"),
    ("toml budget", ["experiment", "huge_budget.toml", "--dry-run"], "budget_trials must be in"),
    ("robot start toml", ["robot", "start", "r2", "--config", "nan.toml"], "d_exp_m"),
    ("config empty name", ["optimize", "--config", ""], "give a configuration name"),
    ("experiment empty name", ["experiment", ""], "give a configuration name"),
    ("config device", ["optimize", "--config", "/dev/zero"], "not a regular file"),
    ("experiment device", ["experiment", "/dev/zero"], "not a regular file"),
    # sizes that would run for days
    ("walk far and long", ["walk", "--d-exp", "1e9", "--time-limit", "1e9"], "--d-exp"),
    ("cliff dim", ["optimize", "--problem", "cliff", "--dim", "100000000"], "--dim"),
    ("trials 10^20", ["optimize", "--trials", "100000000000000000000"], "--trials"),
    ("walk size", ["walk", "--video", "v.mp4", "--size", "100000x100000"], "video size"),
    # robot records that contradict the run (d_exp 0.5 m)
    (
        "record beyond d_exp",
        ["robot", "record", "r", "--db", "robot.sqlite", "--distance", "5", "--time", "20"],
        "beyond this run's d_exp",
    ),
    (
        "record too fast",
        ["robot", "record", "r", "--db", "robot.sqlite", "--distance", "0.5", "--time", "0.1"],
        "faster than v_max",
    ),
    (
        "record time 1e300",
        ["robot", "record", "r", "--db", "robot.sqlite", "--distance", "0.1", "--time", "1e300"],
        "the time of a trial must be in",
    ),
    (
        "record distance nan",
        ["robot", "record", "r", "--db", "robot.sqlite", "--distance", "nan", "--time", "3"],
        "finite",
    ),
    (
        "track device",
        ["robot", "record", "r", "--db", "robot.sqlite", "--track", "/dev/zero"],
        "not",
    ),
    (
        "track missing column",
        ["robot", "record", "r", "--db", "robot.sqlite", "--track", "no_y.csv"],
        "no column 'y'",
    ),
    (
        "track other names",
        ["robot", "record", "r", "--db", "robot.sqlite", "--track", "time_header.csv"],
        "no column 't'",
    ),
    (
        "track backwards",
        ["robot", "record", "r", "--db", "robot.sqlite", "--track", "far.csv"],
        "time goes backwards",
    ),
    (
        "void a pending trial",
        ["robot", "void", "r", "--db", "robot.sqlite", "--trial", "2", "--why", "typo"],
        "trial 2 is not recorded",
    ),
    (
        "void without reason",
        ["robot", "void", "r", "--db", "robot.sqlite", "--trial", "1", "--why", " "],
        "say why",
    ),
    ("robot start other settings", ["robot", "start", "r", "--db", "robot.sqlite"], "other"),
    # re-evaluations of runs that cannot have them, or at budgets they do not have
    (
        "reevaluate past the budget",
        ["reevaluate", "--db", "good.sqlite", "--run", "syn", "--at", "7"],
        "give n in [1, 6]",
    ),
    ("reevaluate an unknown run", ["reevaluate", "--db", "good.sqlite", "--run", "x"], "no run"),
    ("reevaluate a robot run", ["reevaluate", "--db", "robot.sqlite", "--run", "r"], "robot"),
    ("reevaluate no run named", ["reevaluate", "--db", "good.sqlite"], "--run NAME"),
    ("missing db", ["status", "--db", "missing.sqlite"], "no such database"),
    ("robot next missing db", ["robot", "next", "r", "--db", "missing.sqlite"], "no such"),
    # what a new team found would cost trials or trust
    ("robot next, --db forgotten", ["robot", "next", "r"], "no such database (the default; "),
    (
        "robot record, --db forgotten",
        ["robot", "record", "r", "--fell", "--distance", "0", "--time", "3"],
        "was --db forgotten?",
    ),
    (
        "robot start: no search, new db",
        ["robot", "start", "x", "--config", "hand-tuned", "--db", "new/new.sqlite"],
        "runs no search",
    ),
    (
        "robot start in a study's db",
        ["robot", "start", "x", "--trials", "4", "--db", "good.sqlite"],
        "a robot run goes in a database of its own",
    ),
    (
        "optimize: no search, new db",
        ["optimize", "--config", "hand-tuned", "--db", "new/new.sqlite"],
        "runs no search",
    ),
    ("fixed out of range", ["robot", "start", "x", "--config", "fixed.toml"], "lean: fixed = 0.5"),
    ("walk set twice", ["walk", "--set", "psi=1.8", "--set", "psi=2.0"], "psi given twice"),
    (
        "track column twice",
        ["robot", "record", "r", "--db", "robot.sqlite", "--track", "twice.csv"],
        "column 't' twice",
    ),
]
for _argv in (
    ["robot", "start", "r", "--trials", "4", "--d-exp", "0.5"],
    ["robot", "next", "r"],
    ["robot", "record", "r", "--distance", "0.1", "--time", "3"],
    ["robot", "discard", "r", "--why", "typo"],
    ["robot", "status", "r", "--no-plot"],
):
    # a damage of the lab's own tables is found before the robot walks, not at its record
    EXPLICIT.append(
        (f"{' '.join(_argv)} on labdamaged", [*_argv, "--db", "labdamaged.sqlite"], "lab_issued")
    )
for _command, _argv in DB_COMMANDS.items():
    for _db, _needle in BAD_DATABASES.items():
        EXPLICIT.append((f"{_command} on {_db}", [*_argv, "--db", _db], _needle))


# --- the folder every case starts from ---------------------------------------------------


@pytest.fixture(scope="module")
def template(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder of files every case gets a fresh copy of."""
    root = tmp_path_factory.mktemp("bad-input") / "template"
    root.mkdir()
    (root / "syn.toml").write_text(SYNTHETIC_TOML)
    for name, text in {**TOMLS, **TRACKS, "fixed.toml": FIXED_TOML}.items():
        (root / name).write_text(text)
    db, robot = str(root / "good.sqlite"), str(root / "robot.sqlite")
    argv = ["experiment", str(root / "syn.toml"), "--workers", "1", "--quiet", "--db", db]
    assert gaitopt(argv) == 0
    for argv in (
        ["robot", "start", "r", "--trials", "4", "--d-exp", "0.5"],
        ["robot", "next", "r", "--out", str(root / "r.next.json")],
        ["robot", "record", "r", "--distance", "0.2", "--time", "4"],
        ["robot", "next", "r", "--out", str(root / "r.next.json")],
    ):
        assert gaitopt([*argv, "--db", robot]) == 0, argv
    good = (root / "good.sqlite").read_bytes()
    (root / "db.csv").write_bytes(good)  # a database whatever its name says
    (root / "corrupt.sqlite").write_bytes(_damaged(good))
    for name, source, statement in (
        ("renamed.sqlite", db, "ALTER TABLE trials RENAME COLUMN fitness TO f"),
        ("labdamaged.sqlite", robot, "ALTER TABLE lab_issued RENAME COLUMN x TO x_old"),
    ):
        shutil.copy(source, root / name)
        conn = sqlite3.connect(root / name)
        conn.execute(statement)
        conn.commit()
        conn.execute("PRAGMA journal_mode=DELETE")  # as another tool may leave it
        conn.close()
    (root / "empty.sqlite").write_bytes(b"")
    (root / "text.sqlite").write_text("not a database\n")
    (root / "afile").write_text("a file, not a folder\n")
    (root / "notes.txt").write_text("some notes, not an archive\n")
    (root / "adir.json").mkdir()
    (root / "dir.csv").mkdir()
    return root


def _damaged(image: bytes, page_bytes: int = 4096) -> bytes:
    """The database image with the headers of every other b-tree page zeroed."""
    out = bytearray(image)
    for start in range(2 * page_bytes, len(out), 2 * page_bytes):
        out[start : start + 16] = bytes(16)
    return bytes(out)


def _snapshot(root: Path) -> dict[str, bytes | None]:
    """Every path under ``root`` -> its bytes (None for folders and ``.lock`` files)."""
    out: dict[str, bytes | None] = {}
    for path in sorted(root.rglob("*")):
        rel = str(path.relative_to(root))
        keep_bytes = path.is_file() and not path.name.endswith(".lock")
        out[rel] = path.read_bytes() if keep_bytes else None
    return out


# --- the table ---------------------------------------------------------------------------


def _leaf_parsers(
    parser: argparse.ArgumentParser, path: tuple[str, ...] = ()
) -> dict[tuple[str, ...], argparse.ArgumentParser]:
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        return {path: parser}
    out = {}
    for name, child in subs[0].choices.items():
        out.update(_leaf_parsers(child, (*path, name)))
    return out


def _takes_a_number(action: argparse.Action) -> bool:
    kind = action.type
    return action.option_strings != [] and (
        hasattr(kind, "range")
        or kind in (int, float)
        or getattr(kind, "__name__", "") in ("positive_int", "non_negative_int")
    )


def numeric_cases() -> list[tuple[str, list[str], str]]:
    """Every numeric option of every subcommand, with every value of BAD_NUMBERS."""
    cases = []
    for path, parser in _leaf_parsers(build_parser()).items():
        for action in parser._actions:
            if not _takes_a_number(action):
                continue
            option = max(action.option_strings, key=len)
            for bad in BAD_NUMBERS:
                argv = [*path, *MINIMAL.get(path, []), f"{option}={bad}"]
                cases.append((f"{' '.join(path)} {option}={bad}", argv, option))
    return cases


def test_every_subcommand_has_its_minimal_arguments():
    missing = sorted(set(_leaf_parsers(build_parser())) - set(MINIMAL))
    assert not missing, (
        f"add the least arguments of {missing} to MINIMAL in {__file__}, so that the "
        "bad-input sweep covers their options"
    )


def test_the_sweep_covers_every_kind_of_numeric_option():
    options = {case[2] for case in numeric_cases()}
    # the options issue 13 found taking nonsense: all are in the table
    assert {"--seed", "--first-seed", "--time-limit", "--d-exp", "--trials", "--dim"} <= options


def _run_all(
    template: Path,
    tmp_path: Path,
    cases: list[tuple[str, list[str], str]],
    *,
    uid: int | None = None,
    in_place: bool = False,
) -> list:
    """Run every case in its own copy of ``template`` (or in ``template`` itself:
    ``in_place``), as user ``uid`` if given; returns (case, rc, err, out, changed)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    proc = subprocess.Popen(
        [sys.executable, str(RUNNER)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    assert proc.stdin is not None and proc.stdout is not None
    results = []
    try:
        for i, case in enumerate(cases):
            folder = template if in_place else tmp_path / f"case{i}"
            if not in_place:
                shutil.copytree(template, folder, symlinks=True)
            before = _snapshot(folder)
            prefix = str(tmp_path / f"case{i}")
            job = {"argv": case[1], "cwd": str(folder), "out": prefix, "uid": uid}
            proc.stdin.write(json.dumps(job))
            proc.stdin.write("\n")
            proc.stdin.flush()
            rc = json.loads(proc.stdout.readline())["rc"]
            err = Path(prefix + ".err").read_text()
            out = Path(prefix + ".out").read_text()
            after = _snapshot(folder)
            changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
            changed += sorted(set(before) ^ set(after))
            results.append((case, rc, err, out, sorted(set(changed))))
            if not in_place:
                shutil.rmtree(folder)
    finally:
        proc.stdin.close()
        proc.wait(timeout=60)
    return results


def test_bad_input_is_one_line_exit_2_and_changes_no_file(template, tmp_path):
    cases = numeric_cases() + EXPLICIT
    failures = []
    for (name, argv, needle), rc, err, _out, changed in _run_all(template, tmp_path, cases):
        problems = []
        if rc != 2:
            problems.append(f"exit code {rc}")
        if "Traceback" in err or err.count("\n") != 1 or not err.endswith("\n"):
            problems.append(f"{err.count(chr(10))} lines on stderr")
        if not err.startswith("gaitopt"):
            problems.append("stderr does not start with 'gaitopt'")
        if needle not in err:
            problems.append(f"no {needle!r} in the message")
        if changed:
            problems.append(f"files changed: {changed}")
        if problems:
            failures.append(f"{name} ({' '.join(argv)}): {'; '.join(problems)}\n    {err!r}")
    assert not failures, f"{len(failures)} of {len(cases)} cases:\n" + "\n".join(failures)


READ_ONLY_COMMANDS = {
    "status": ["status", "--db", "DB"],
    "status --json": ["status", "--db", "DB", "--json"],
    "robot status": ["robot", "status", "r", "--db", "robot.sqlite", "--no-plot"],
    "experiment --dry-run": ["experiment", "syn.toml", "--db", "DB", "--dry-run", "--quiet"],
}


def test_read_only_commands_create_and_change_nothing(template, tmp_path):
    """On a good database, reading commands succeed and write nothing."""
    cases = [
        (name, [a.replace("DB", "good.sqlite") for a in argv], "")
        for name, argv in READ_ONLY_COMMANDS.items()
    ]
    for (name, _, _), rc, err, _, changed in _run_all(template, tmp_path, cases):
        assert rc == 0, (name, err)
        assert changed == [], (name, changed)


NOBODY = 65534


def test_read_only_commands_work_on_a_database_the_user_may_only_read(template, tmp_path):
    """The database and its folder read-only for the user the commands run as.

    Run as root (as CI does), the commands run as ``nobody`` (root may write any
    file), in a folder outside pytest's private one.
    """
    as_root = os.geteuid() == 0
    folder = Path(tempfile.mkdtemp(prefix="gaitopt-ro-"))
    try:
        shutil.copytree(template, folder / "ro")
        (folder / "ro" / "good.sqlite").chmod(0o444)
        (folder / "ro" / "robot.sqlite").chmod(0o444)
        (folder / "ro").chmod(0o555)
        folder.chmod(0o755)
        cases = [
            (n, [a.replace("DB", "good.sqlite") for a in argv], "")
            for n, argv in READ_ONLY_COMMANDS.items()
            if argv[0] != "experiment"  # the dry run imports the simulator lazily
        ]
        cases.append(("export", ["export", "--db", "good.sqlite", "--out", "../x.csv"], ""))
        folder.chmod(0o777)  # the export's output goes beside the read-only folder
        results = _run_all(
            folder / "ro", tmp_path, cases, uid=NOBODY if as_root else None, in_place=True
        )
        for (name, _, _), rc, err, _, changed in results:
            assert rc == 0 and changed == [], (name, err, changed)
        assert (folder / "x.csv").read_text().count("\n") == 1 + 6 + 1  # header, trials
    finally:
        (folder / "ro").chmod(0o755)
        shutil.rmtree(folder)


def test_the_console_script_behaves_as_the_forked_runner(template, tmp_path):
    """Two cases through ``python -m gaitopt``-style fresh interpreters: same answers."""
    folder = tmp_path / "plain"
    shutil.copytree(template, folder)
    for argv, needle in (
        (["walk", "--seed", "-1"], "--seed"),
        (["status", "--db", "corrupt.sqlite"], "damaged database"),
    ):
        done = subprocess.run(
            [
                sys.executable,
                "-c",
                "import sys; from gaitopt.cli import main; sys.exit(main())",
                *argv,
            ],
            cwd=folder,
            capture_output=True,
            text=True,
            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
            timeout=120,
        )
        assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
        assert needle in done.stderr and "Traceback" not in done.stderr


def _digests(folder: Path) -> dict[str, str | None]:
    """Every path under ``folder`` -> the sha256 of its bytes (None for folders)."""
    import hashlib

    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        if p.is_file()
        else None
        for p in sorted(folder.rglob("*"))
    }


@pytest.mark.parametrize("module", ["matplotlib", "imageio_ffmpeg"])
def test_a_report_without_its_extra_is_refused_before_its_folder_is_made(
    template, tmp_path, monkeypatch, capsys, module
):
    folder = tmp_path / "case"
    shutil.copytree(template, folder)
    before = _digests(folder)
    monkeypatch.setitem(sys.modules, module, None)  # as if it were not installed
    monkeypatch.chdir(folder)
    argv = ["report", "--db", "good.sqlite", "--out", "report"]
    assert gaitopt(argv + (["--no-video"] if module == "matplotlib" else [])) == 2
    err = capsys.readouterr().err
    assert f"pip install 'gaitopt[report]' (no module {module})" in err and err.count("\n") == 1
    assert _digests(folder) == before  # no report/, no report/fig3/
