"""docs/reproduction.md says what the committed study data gives, number for number."""

from __future__ import annotations

import pytest

from tests.repo_scripts import load_script


def _make_reproduction():
    return load_script("docs/make_reproduction.py")


def test_the_pages_generated_blocks_are_what_the_committed_archives_give(tmp_path):
    make = _make_reproduction()
    assert sorted(make.DATA.glob("*.jsonl.xz")), "no committed study data"
    db = make.restored_store(tmp_path)
    generated = make.blocks(db)
    page = make.PAGE.read_text()
    assert make.fill(page, generated) == page, (
        "docs/reproduction.md is stale: run python docs/make_reproduction.py"
    )
    # and the blocks are the data's: every run of the archives is in the status block
    with_runs = generated["status"]
    for archive in make.DATA.glob("*.jsonl.xz"):
        from gaitopt.experiments import archive as arch

        for run in arch.read(archive).runs:
            assert f"\n{run} " in with_runs


def test_fill_replaces_only_the_named_blocks():
    make = _make_reproduction()
    page = (
        "a\n<!-- generated: x -->\nold\n<!-- end: x -->\n"
        "b\n<!-- generated: y -->\nkeep\n<!-- end: y -->\n"
    )
    assert make.fill(page, {"x": "new"}) == page.replace("old", "new")
    with pytest.raises(ValueError, match="no block for z"):
        make.fill(page, {"z": "new"})
