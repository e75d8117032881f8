"""Every image under docs/img/ was drawn by its command from the files as they are now
(docs/img/MANIFEST.json, written by python docs/make_all_images.py)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.repo_scripts import load_script


def _make():
    return load_script("docs/make_all_images.py")


def test_every_committed_image_is_current():
    found = _make().problems()
    assert not found, "images under docs/img/ are not current:\n" + "\n".join(found)


def test_every_job_that_draws_names_a_script_of_docs_and_files_that_exist():
    make = _make()
    for job in make.JOBS:
        if job.frozen:
            assert not job.command and not job.code
            continue
        assert job.script.startswith("docs/make_") and (make.ROOT / job.script).is_file()
        for name in job.code:
            assert (make.ROOT / name).is_file(), f"{job.name}: no {name}"


def test_the_study_box_plots_are_declared_per_archive_with_the_box_plot_code():
    """One box plot per archive, reading that archive; the opening figure and the figure
    of the 200-trial recommendations read them all; the job's code holds what draws them."""
    make = _make()
    study = next(job for job in make.JOBS if job.name == "study")
    archives = sorted(make.STUDY.glob("*.jsonl.xz"))
    assert archives
    boxes = [image for image in study.images if image.path.endswith("/boxplot.png")]
    assert [image.data[0] for image in boxes] == [
        a.relative_to(make.ROOT).as_posix() for a in archives
    ]
    compared = load_script("docs/make_reproduction.py").COMPARED_WITH
    for image in boxes:
        group = image.path.split("/")[1]
        others = tuple(f"docs/data/study/{g}.jsonl.xz" for g, _, _ in compared.get(group, ()))
        assert image.data[1:] == others, image.path
    glance, recommended = [image for image in study.images if image not in boxes]
    assert glance.path == "study/at-a-glance.png"
    assert recommended.path == "study/recommended-200.png"
    assert glance.data == recommended.data == ("docs/data/study/*.jsonl.xz",)
    assert {
        "src/gaitopt/report/box_figure.py",
        "src/gaitopt/report/glance.py",
        "src/gaitopt/report/episodes_figure.py",
    } <= set(study.code)


# The check itself, on a small repository of its own: it must fail where it should.


@pytest.fixture
def repo(tmp_path: Path):
    """A git repository with one drawing script, its code, data and image."""
    make = _make()
    for name, text in {
        "docs/make_x.py": "draw\n",
        "src/draw.py": "code\n",
        "data/a.txt": "1\n",
        "docs/img/x.png": "image\n",
    }.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    job = make.Job(
        "x", ("docs/make_x.py",), ("src/draw.py",), (make.Image("x.png", ("data/a.txt",)),)
    )
    if shutil.which("git"):
        subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
        subprocess.run(["git", "-C", str(tmp_path), "add", "."], check=True)
        subprocess.run(
            ["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@t", "commit",
             "-qm", "x"],
            check=True,
        )  # fmt: skip
    return make, (job,), tmp_path


def test_a_drawn_image_is_current_until_an_input_changes(repo):
    make, jobs, root = repo
    make.write_manifest({"x.png"}, jobs, root)
    assert make.problems(jobs, root) == []
    record = json.loads((root / "docs/img/MANIFEST.json").read_text())["images"]["x.png"]
    assert sorted(record["inputs"]) == ["data/a.txt", "docs/make_x.py", "src/draw.py"]
    (root / "src/draw.py").write_text("code changed\n")
    (found,) = make.problems(jobs, root)
    assert "docs/img/x.png is stale (src/draw.py changed)" in found
    assert "python docs/make_all_images.py --only x" in found


def test_a_changed_data_file_or_image_is_found(repo):
    make, jobs, root = repo
    make.write_manifest({"x.png"}, jobs, root)
    (root / "data/a.txt").write_text("2\n")
    (root / "docs/img/x.png").write_text("touched\n")
    found = make.problems(jobs, root)
    assert any("differs from the image recorded" in line for line in found)
    assert any("(data/a.txt changed)" in line for line in found)


def test_an_image_without_entry_or_an_entry_without_image_is_found(repo):
    make, jobs, root = repo
    make.write_manifest({"x.png"}, jobs, root)
    (root / "docs/img/stray.png").write_text("?\n")
    (root / "docs/img/x.png").unlink()
    found = make.problems(jobs, root)
    assert any(line.startswith("docs/img/stray.png is not in MANIFEST.json") for line in found)
    assert any(
        line.startswith("docs/img/x.png is missing: run python docs/make_all_images.py --only x")
        for line in found
    )


def test_a_changed_declaration_is_found(repo):
    make, (job,), root = repo
    make.write_manifest({"x.png"}, (job,), root)
    (root / "src/more.py").write_text("more\n")
    more = make.Job(job.name, job.command, (*job.code, "src/more.py"), job.images)
    (found,) = make.problems((more,), root)
    assert "its declared inputs changed" in found


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_an_image_drawn_before_the_manifest_is_adopted_from_its_commit(repo):
    make, jobs, root = repo
    (root / "src/draw.py").write_text("code changed after the image\n")
    make.write_manifest(set(), jobs, root)  # no entry yet: taken from git
    record = json.loads((root / "docs/img/MANIFEST.json").read_text())["images"]["x.png"]
    assert "drawn_in" in record
    (found,) = make.problems(jobs, root)
    assert "(src/draw.py changed)" in found


def test_a_frozen_image_needs_only_its_own_record(repo):
    make, _, root = repo
    frozen = (make.Job("old", (), (), (make.Image("x.png"),), frozen="a past run"),)
    make.write_manifest(set(), frozen, root)
    assert make.problems(frozen, root) == []
    (root / "src/draw.py").write_text("anything\n")
    assert make.problems(frozen, root) == []
    with pytest.raises(ValueError, match="not redrawn"):
        make.chosen(["fig2-5x200-boxplot.png"])


def test_a_name_that_is_no_job_or_image_is_refused(capsys):
    make = _make()
    with pytest.raises(ValueError, match="no job or image 'nope'"):
        make.chosen(["nope"])
    assert [job.name for job in make.chosen(["report-page.png", "study"])] == [
        "report-page",
        "study",
    ]
    assert load_script("docs/make_images.py").main(["nope.png"]) == 2
    assert "unknown image nope.png" in capsys.readouterr().out


def test_a_missing_package_program_or_folder_is_found():
    make = _make()
    assert make.Need("module", "no_such_module_for_gaitopt", "").missing()
    assert make.Need("program", "no-such-program-for-gaitopt", "").missing()
    assert make.Need("path", "docs/no-such-folder", "").missing()
    assert not make.Need("path", "docs/data/study", "").missing()
    assert not make.Need("module", "json", "").missing()
