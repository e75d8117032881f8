"""The benchmark scripts' own logic (not their timings): bench/optimizers_synthetic.py."""

from __future__ import annotations

import json
from pathlib import Path

from tests.repo_scripts import load_script


def _synthetic_bench():
    return load_script("bench/optimizers_synthetic.py")


def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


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
