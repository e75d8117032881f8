"""gaitopt stress --journal: a stress test stopped part-way resumes with the same cells."""

from __future__ import annotations

import json

import pytest

from gaitopt.cli import main
from gaitopt.definition.trial import TrialDefinition
from gaitopt.params import DEFAULTS
from gaitopt.stress import conditions as cond
from gaitopt.stress import walks as walks_module
from gaitopt.stress.journal import Journal, JournalError
from gaitopt.stress.walks import Gait, stress

SHORT = TrialDefinition(d_exp_m=0.25, time_limit_s=6.0)
SEEDS = range(2, 5)


def _gaits() -> list[Gait]:
    return [Gait("hand-tuned", DEFAULTS), Gait("fast", DEFAULTS.replace(psi=2.2, a_swing=0.15))]


def _conditions() -> list[cond.Condition]:
    ladder = {c.name: c for c in cond.default_ladder()}
    return [ladder["model"], ladder["robot B"]]


class _StopAfter:
    """A progress callback that interrupts the stress test after ``n`` walks (a kill)."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __call__(self, done: int, _total: int) -> None:
        if done >= self.n:
            raise KeyboardInterrupt


def _lines(path) -> list[str]:
    return path.read_text().splitlines()


def test_a_stopped_stress_test_resumes_with_the_cells_of_an_uninterrupted_one(tmp_path):
    whole = stress(_gaits(), _conditions(), SEEDS, base=SHORT)
    path = tmp_path / "walks.jsonl"
    with Journal(path) as journal, pytest.raises(KeyboardInterrupt):
        stress(_gaits(), _conditions(), SEEDS, base=SHORT, progress=_StopAfter(5), store=journal)
    assert len(_lines(path)) == 1 + 5  # the header and the five walks done
    seen: list[int] = []
    with Journal(path) as journal:
        assert len(journal.walks) == 5
        resumed = stress(
            _gaits(),
            _conditions(),
            SEEDS,
            base=SHORT,
            progress=lambda done, _total: seen.append(done),
            store=journal,
        )
    assert resumed == whole
    total = len(_gaits()) * len(_conditions()) * len(SEEDS)
    assert seen[0] == 5 and seen[-1] == total and len(seen) == 1 + total - 5
    assert len(_lines(path)) == 1 + total  # every walk once


def test_a_journal_walks_nothing_it_already_holds(tmp_path, monkeypatch):
    path = tmp_path / "walks.jsonl"
    with Journal(path) as journal:
        first = stress(_gaits(), _conditions(), SEEDS, base=SHORT, store=journal)

    def no_walk(task):
        raise AssertionError(f"walked again: {task}")

    monkeypatch.setattr(walks_module, "_walk", no_walk)
    with Journal(path) as journal:
        again = stress(_gaits(), _conditions(), SEEDS, base=SHORT, store=journal)
    assert again == first
    # another distance is another walk: the key covers the trial definition
    with Journal(path) as journal, pytest.raises(AssertionError, match="walked again"):
        stress(_gaits(), _conditions(), SEEDS, base=SHORT.replace(d_exp_m=0.3), store=journal)


def test_a_line_cut_off_by_a_kill_is_dropped_and_walked_again(tmp_path):
    path = tmp_path / "walks.jsonl"
    with Journal(path) as journal:
        whole = stress(_gaits(), _conditions()[:1], SEEDS, base=SHORT, store=journal)
    text = path.read_text()
    cut = text[: len(text) - 20]  # the last walk's line, cut short
    path.write_text(cut)
    with Journal(path) as journal:
        assert len(journal.walks) == len(whole) * len(SEEDS) - 1
        assert stress(_gaits(), _conditions()[:1], SEEDS, base=SHORT, store=journal) == whole
    assert path.read_text().endswith("\n")
    for line in _lines(path):
        json.loads(line)  # the cut line is gone, not joined to the next one


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda lines: [lines[0], "{not json", *lines[1:]], "line 2 is not JSON"),
        (lambda lines: [lines[0], '{"key": "x"}', *lines[1:]], "line 2 is not a walk"),
        (lambda lines: ['{"format": "something else"}', *lines[1:]], "not a gaitopt stress"),
        (
            lambda lines: [lines[0].replace('"mujoco":"', '"mujoco":"0.'), *lines[1:]],
            "its walks may differ",
        ),
    ],
)
def test_a_damaged_or_foreign_journal_is_refused_and_left_as_it_was(tmp_path, damage, message):
    path = tmp_path / "walks.jsonl"
    with Journal(path) as journal:
        stress(_gaits()[:1], _conditions()[:1], SEEDS, base=SHORT, store=journal)
    path.write_text("\n".join(damage(_lines(path))) + "\n")
    before = path.read_text()
    with pytest.raises(JournalError, match=message):
        Journal(path).__enter__()
    assert path.read_text() == before


def test_a_journal_in_use_is_refused(tmp_path):
    path = tmp_path / "walks.jsonl"
    with Journal(path), pytest.raises(JournalError, match="another gaitopt stress"):
        Journal(path).__enter__()
    with Journal(path) as journal:  # free again once the first has closed
        assert journal.walks == {}


def test_the_command_resumes_from_its_journal(tmp_path, capsys, monkeypatch):
    journal = tmp_path / "walks.jsonl"
    args = ["stress", "--seeds", "2", "--d-exp", "0.2", "--set", "psi=2.0", "--workers", "1",
            "--journal", str(journal), "--json"]  # fmt: skip
    assert main(args) == 0
    first = json.loads(capsys.readouterr().out)
    n_walks = 2 * 2 * len(cond.default_ladder())
    assert len(_lines(journal)) == 1 + n_walks

    def no_walk(task):
        raise AssertionError("walked again")

    monkeypatch.setattr(walks_module, "_walk", no_walk)
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out) == first
    assert len(_lines(journal)) == 1 + n_walks


def test_the_command_refuses_a_damaged_journal_in_one_line(tmp_path, capsys):
    journal = tmp_path / "walks.jsonl"
    journal.write_text("not a journal\n")
    args = ["stress", "--seeds", "1", "--d-exp", "0.2", "--workers", "1",
            "--journal", str(journal)]  # fmt: skip
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert "line 1 is not JSON" in err and len(err.splitlines()) == 1
    assert journal.read_text() == "not a journal\n"
