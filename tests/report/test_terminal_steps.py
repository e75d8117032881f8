"""What long commands say on stderr while they work: on a terminal only."""

from __future__ import annotations

import pytest

from gaitopt.cli import main
from gaitopt.experiments.opening import open_store


class Terminal:
    """A stderr that says it is a terminal and keeps what is written to it."""

    def __init__(self) -> None:
        self.text = ""

    def isatty(self) -> bool:
        return True

    def write(self, text: str) -> int:
        self.text += text
        return len(text)

    def flush(self) -> None:
        pass


def as_terminal(monkeypatch: pytest.MonkeyPatch) -> Terminal:
    """stderr replaced by a :class:`Terminal` (inside the test: pytest's capture sets its
    own stderr once the fixtures are set up)."""
    stream = Terminal()
    monkeypatch.setattr("sys.stderr", stream)
    return stream


def _runs(db) -> int:
    with open_store(db, read_only=True) as store:
        return len(store.runs())


def test_findings_names_its_steps_on_a_terminal_and_gives_the_same_result(
    tiny_db, capsys, monkeypatch
):
    terminal = as_terminal(monkeypatch)
    runs = _runs(tiny_db)
    assert runs > 1
    assert main(["findings", "--db", str(tiny_db)]) == 0
    lines = terminal.text.splitlines()
    assert lines[0] == f"findings: reading the trials of {runs} runs"
    assert "findings: replaying race-cma's episodes (how sure it says it is)" in lines
    assert lines[-1] == "findings: testing the findings"
    plain = capsys.readouterr().out
    terminal.text = ""
    assert main(["findings", "--db", str(tiny_db), "--quiet"]) == 0
    assert terminal.text == "" and capsys.readouterr().out == plain
    monkeypatch.undo()  # into a file or pipe (capsys): the result only
    assert main(["findings", "--db", str(tiny_db)]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == plain


def test_export_and_import_name_their_steps_on_a_terminal(tiny_db, tmp_path, monkeypatch):
    terminal = as_terminal(monkeypatch)
    runs = _runs(tiny_db)
    out = tmp_path / "all.jsonl.xz"
    assert main(["export", "--db", str(tiny_db), "--out", str(out)]) == 0
    lines = terminal.text.splitlines()
    assert lines[0] == f"export: reading the {runs} runs of {tiny_db}"
    assert lines[1].startswith("export: compressing ") and lines[1].endswith(f" trials into {out}")
    assert lines[2].startswith(f"{runs} runs, ")  # the summary, as before
    terminal.text = ""
    copy = tmp_path / "copy.sqlite"
    assert main(["import", str(out), "--db", str(copy)]) == 0
    lines = terminal.text.splitlines()
    assert lines[0] == f"import: reading {out}"
    assert lines[1].startswith("import: checking and storing its ")
    assert lines[2].startswith(f"{out}: {runs} runs added")
    assert _runs(copy) == runs


def test_export_says_only_its_summary_into_a_file_or_pipe(tiny_db, tmp_path, capsys):
    out = tmp_path / "all.jsonl.xz"
    assert main(["export", "--db", str(tiny_db), "--out", str(out)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "trials written to" in err[0]
    with open_store(tiny_db, read_only=True) as store:
        one = store.runs()[0].name
    assert main(["export", "--db", str(tiny_db), "--run", one, "--out", str(out)]) == 0
    assert capsys.readouterr().err.startswith("1 run, ")  # not "1 runs"
