"""docs/reproduction.md says what the committed study data gives, number for number."""

from __future__ import annotations

import pytest

from tests.repo_scripts import load_script


def _make_reproduction():
    return load_script("docs/make_reproduction.py")


@pytest.fixture(scope="module")
def restored(tmp_path_factory):
    """A store that imports every committed archive, as the page's script builds it."""
    make = _make_reproduction()
    assert sorted(make.DATA.glob("*.jsonl.xz")), "no committed study data"
    return make.restored_store(tmp_path_factory.mktemp("study"))


def test_the_pages_generated_blocks_are_what_the_committed_archives_give(restored):
    make = _make_reproduction()
    db = restored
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


def test_every_run_of_the_study_is_finished_at_the_papers_size(restored):
    # every run of its four groups finished at E = 10 episodes of 1000 trials
    # (race-cma-200: 200), K = R = 10, its E x K x R re-evaluations stored
    from gaitopt.experiments.opening import open_store
    from gaitopt.report import data

    with open_store(restored, read_only=True) as store:
        groups = {e.name: e for e in data.load_experiments(store)}
    for group in ("fig3", "fig2", "peers", "params"):
        for run in groups[group].runs:
            identity = run.identity
            protocol = identity["protocol"]
            assert (protocol["top_k"], protocol["reevals"]) == (10, 10), run.name
            assert len(run.reevals) == 10 * 10 * 10, run.name
            if identity["optimizer"]["method"] != "reference":  # the hand-tuned gait: no search
                assert run.episodes_planned == 10 and run.episodes_done == 10, run.name
                budget = identity["budget_trials"]
                assert budget == (200 if run.name == "race-cma-200" else 1000), run.name
                assert [len(t) for _, t in sorted(run.search.items())] == [budget] * 10


def test_fill_replaces_only_the_named_blocks():
    make = _make_reproduction()
    page = (
        "a\n<!-- generated: x -->\nold\n<!-- end: x -->\n"
        "b\n<!-- generated: y -->\nkeep\n<!-- end: y -->\n"
    )
    assert make.fill(page, {"x": "new"}) == page.replace("old", "new")
    with pytest.raises(ValueError, match="no block for z"):
        make.fill(page, {"z": "new"})


def _outside_sec9(page: str) -> str:
    """The page without its Sec. IX section (edited with the stand-in runs)."""
    head, _, rest = page.partition("## Sec. IX:")
    _, _, tail = rest.partition("\n## ")
    return head + tail


def test_the_page_opens_with_the_study_at_a_glance_and_defines_its_terms():
    make = _make_reproduction()
    page = make.PAGE.read_text()
    first_heading = page.index("\n## ")
    first_image = page.index("![")
    assert first_image < first_heading  # the picture before any section
    assert page[first_image:].split("(", 1)[1].startswith("img/study/at-a-glance.png)")
    assert make.GLANCE.is_file() and make.GLANCE.read_bytes()[:4] == b"\x89PNG"
    # then the verdict table, then the terms, before the first section
    glance = page.index("<!-- generated: glance -->")
    terms = page.index("**Terms**")
    assert first_image < glance < terms < first_heading
    defined = page[terms:first_heading]
    for term in ("Episode", "Re-evaluation", "Episode as the unit", "Pooled", "Verdicts"):
        assert f"- **{term}**" in defined, term
    # the words the summary uses are not used before they are defined
    before = page[:terms].split("<!-- end: glance -->")[1]
    for word in ("pooled", "episode as the unit", "told its budget", "`confirm`"):
        assert word not in before.lower(), word


def test_the_page_names_no_dates_of_work_and_no_table_is_too_wide():
    import re

    page = _outside_sec9(_make_reproduction().PAGE.read_text())
    assert not re.search(r"\b20\d\d-\d\d-\d\d\b", page)
    assert not re.search(r"\bUTC\b|working session|\bsitting\b|[Ii]ssue \d", page)
    widest = max(line.count("|") - 1 for line in page.splitlines() if line.startswith("|"))
    assert widest <= 10  # more columns than that scroll sideways on a laptop
