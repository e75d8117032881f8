"""Redraw the committed images under docs/img/ and record what drew each one.

    python docs/make_all_images.py                   # every image (about 15 min on two cores)
    python docs/make_all_images.py --only film-still study   # jobs (or image paths) by name
    python docs/make_all_images.py --list            # the jobs, their images, current or not
    python docs/make_all_images.py --check           # exit 1 if an image is not current
    python docs/make_all_images.py --manifest-only   # write docs/img/MANIFEST.json, draw nothing

Each job below runs one script of docs/ (as its own process, PYTHONPATH=src) that
draws some images. After a job has run, docs/img/MANIFEST.json records for each of its
images the SHA-256 of the image and of its inputs: the script, the source files that
draw the image (declared per job below: the figure's or film's modules, not every
module the command imports) and the data files it reads (declared per image).
tests/report/test_images_current.py fails when an input differs from its record, when
an image under docs/img/ has no entry, or when an entry's image is missing.

An image with no entry that is already committed gets one from git: its inputs as they
were in the commit that last changed the image (so an image drawn before this manifest
existed is current only if its inputs have not changed since). A frozen job's images
(a record of a past run whose store is not in the repository) are listed, not redrawn.
Missing Python packages or programs are named before anything is drawn (exit 2);
``--skip-missing`` draws what it can.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs" / "img"
MANIFEST = IMG / "MANIFEST.json"
STUDY = ROOT / "docs" / "data" / "study"
REPORT = "src/gaitopt/report/"


@dataclass(frozen=True)
class Need:
    """What a job needs, and how to get it: a Python module (``kind="module"``), a
    program on PATH (``"program"``) or a repository path (``"path"``; without it the
    job has nothing to draw from and is skipped)."""

    kind: str
    name: str
    hint: str

    def missing(self) -> bool:
        if self.kind == "module":
            return importlib.util.find_spec(self.name) is None
        if self.kind == "path":
            return not (ROOT / self.name).exists()
        return shutil.which(self.name) is None


@dataclass(frozen=True)
class Image:
    """One image under docs/img/ (``path``, relative to it) and the data files it reads
    (repository-relative paths; a ``*`` pattern stands for the files it matches)."""

    path: str
    data: tuple[str, ...] = ()


@dataclass(frozen=True)
class Job:
    """One command of the repository that draws ``images``.

    ``command``: the arguments after ``python`` (the script first, repository-relative);
    ``code``: the source files that draw the images, beside the script;
    ``needs``: what it cannot run without; ``frozen``: if not empty, why the images are
    not redrawn (and then ``command`` is empty)."""

    name: str
    command: tuple[str, ...]
    code: tuple[str, ...]
    images: tuple[Image, ...]
    needs: tuple[Need, ...] = ()
    frozen: str = ""

    @property
    def script(self) -> str:
        return self.command[0] if self.command else ""

    @property
    def rerun(self) -> str:
        """The command that redraws this job's images."""
        return f"python docs/make_all_images.py --only {self.name}"


REPORT_EXTRA = "the report's extra: pip install -e '.[sim,report]'"
SYSTEM = "the system packages: .ci/install-system-packages.sh"
MUJOCO = Need("module", "mujoco", REPORT_EXTRA)
MATPLOTLIB = Need("module", "matplotlib", REPORT_EXTRA)
PILLOW = Need("module", "PIL", REPORT_EXTRA)
FFMPEG = Need("module", "imageio_ffmpeg", REPORT_EXTRA)
OPENGL = Need("module", "OpenGL", REPORT_EXTRA)
CHROMIUM = Need("program", "chromium", SYSTEM)
FILM = (MUJOCO, MATPLOTLIB, PILLOW, FFMPEG, OPENGL)

FILM_CODE = (
    *(
        REPORT + name
        for name in (
            "video.py",
            "filmer.py",
            "film_model.py",
            "film_settings.py",
            "film_view.py",
            "overlay.py",
        )
    ),
    "src/gaitopt/cli/walk.py",
)
"""The film: the filmed trial (video.py), its frames (filmer.py, film_*.py), the
text drawn over them (overlay.py) and the title ``gaitopt walk`` gives it (cli/walk.py)."""
BOX_PLOT_CODE = tuple(REPORT + name for name in ("box_figure.py", "figures.py", "labels.py"))
"""The report's box plot: box_figure.py draws it with figures.py's helpers and
labels.py's names of the configurations."""
PAGE_TOP_CODE = tuple(
    REPORT + name for name in ("html.py", "html_parts.py", "page_answer.py", "page_results.py")
)
"""The top of a report page: its head and note (html.py), style sheet (html_parts.py),
opening answer (page_answer.py), the runs table (page_results.py); below them the box
plot (BOX_PLOT_CODE)."""


STUDY_COMPARED_WITH = {"tuning": ("peers", "confirm")}
"""Groups whose box plot shows runs of other groups beside their own (make_reproduction's
COMPARED_WITH): those groups' archives are its data too."""


def _study_images() -> tuple[Image, ...]:
    """One box plot per archive of docs/data/study/ (the report names its folder after
    the experiment, which is the archive's name), reading that archive and those of
    :data:`STUDY_COMPARED_WITH`."""
    images = []
    for archive in sorted(STUDY.glob("*.jsonl.xz")):
        group = archive.name.removesuffix(".jsonl.xz")
        others = (_rel(STUDY / f"{g}.jsonl.xz") for g in STUDY_COMPARED_WITH.get(group, ()))
        images.append(Image(f"study/{group}/boxplot.png", (_rel(archive), *others)))
    return tuple(images)


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


JOBS = (
    Job(
        "film-still",
        ("docs/make_images.py", "film-still.png"),
        FILM_CODE,
        (Image("film-still.png"),),
        FILM,
    ),
    Job(
        "report-page",
        ("docs/make_images.py", "report-page.png"),
        PAGE_TOP_CODE + BOX_PLOT_CODE,
        (Image("report-page.png"),),
        (MUJOCO, MATPLOTLIB, PILLOW, CHROMIUM),
    ),
    Job(
        "report-page-full",
        ("docs/make_images.py", "report-page-full.png"),
        PAGE_TOP_CODE + BOX_PLOT_CODE,
        (Image("report-page-full.png", ("docs/data/study/fig2.jsonl.xz",)),),
        (MUJOCO, MATPLOTLIB, PILLOW, CHROMIUM),
    ),
    # docs/make_reproduction.py draws the box plots and the page's opening figure (the
    # study at a glance, report/glance.py, from every archive's findings).
    Job(
        "study",
        ("docs/make_reproduction.py",),
        (*BOX_PLOT_CODE, REPORT + "glance.py", REPORT + "episodes_figure.py"),
        (
            *_study_images(),
            Image("study/at-a-glance.png", ("docs/data/study/*.jsonl.xz",)),
            Image("study/recommended-200.png", ("docs/data/study/*.jsonl.xz",)),
        ),
        (MUJOCO, MATPLOTLIB),
    ),
    # The reproduction page's first screen: docs/reproduction.md rendered to HTML, with
    # the opening figure its first screen shows.
    Job(
        "reproduction-page",
        ("docs/make_images.py", "reproduction-page.png"),
        (),
        (
            Image(
                "reproduction-page.png",
                ("docs/reproduction.md", "docs/img/study/at-a-glance.png"),
            ),
        ),
        (Need("module", "markdown", "pip install -e '.[docs]'"), PILLOW, CHROMIUM),
    ),
    Job(
        "field-page",
        ("docs/make_field_images.py",),
        ("src/gaitopt/lab/static/operator.html",),
        (Image("field-page-phone.png"), Image("field-page-laptop.png")),
        (
            Need("module", "starlette", "the field extra: pip install -e '.[field]'"),
            Need("module", "uvicorn", "the field extra: pip install -e '.[field]'"),
            Need("module", "selenium", "the browser extra: pip install -e '.[browser]'"),
            CHROMIUM,
            Need("program", "chromedriver", SYSTEM),
        ),
    ),
    Job(
        "own-robot",
        ("docs/make_own_robot_images.py",),
        FILM_CODE,
        (
            Image("own-robot-kid-big.png", ("examples/robots/kid_big.toml",)),
            Image("own-robot-kid-offset.png", ("examples/robots/kid_offset.toml",)),
        ),
        FILM,
    ),
    Job(
        "sec9",
        ("docs/make_sec9.py",),
        (),  # the script draws the figure itself (its plot())
        (Image("sec9-fig5.png", ("docs/data/sec9/*.jsonl.xz", "docs/data/sec9/rewalks.json")),),
        (Need("path", "docs/data/sec9", "its archives come from scripts/sec9.sh"), MATPLOTLIB),
    ),
    Job(
        "robustness",
        ("docs/make_robustness.py", "--figure"),
        (),  # the script draws the figure itself (its draw_group())
        (Image("robust-group.png", ("docs/data/robust/stress-*.json",)),),
        (MATPLOTLIB,),
    ),
    Job(
        "experiments-5x200",
        (),
        (),
        (Image("fig2-5x200-boxplot.png"), Image("fig3-5x200-boxplot.png")),
        frozen="docs/experiments.md's record of two 5 x 200-trial runs; their stores are "
        "not in the repository (the study's box plots are the current ones)",
    ),
)
"""Every job, in the order ``make_all_images.py`` runs them. An image added to docs/img/
is one ``Image`` in its job (or one new job)."""


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def inputs(job: Job, image: Image, root: Path = ROOT) -> list[str]:
    """The repository-relative files that draw ``image``: the script, the job's code and
    the image's data (patterns expanded in ``root``), sorted."""
    files = set(job.code) | ({job.script} if job.script else set())
    for pattern in image.data:
        if "*" in pattern:
            files |= {_rel_to(p, root) for p in root.glob(pattern)}
        else:
            files.add(pattern)
    return sorted(files)


def _rel_to(path: Path, root: Path) -> str:
    return path.relative_to(root).as_posix()


def entry(job: Job, image: Image, root: Path = ROOT) -> dict[str, object]:
    """The manifest's entry for ``image`` as the files are now."""
    record: dict[str, object] = {
        "job": job.name,
        "sha256": sha256(root / "docs" / "img" / image.path),
    }
    if job.frozen:
        record["frozen"] = job.frozen
        return record
    record["command"] = job.rerun
    record["inputs"] = {name: _hash_or_absent(root / name) for name in inputs(job, image, root)}
    return record


def _hash_or_absent(path: Path) -> str:
    return sha256(path) if path.is_file() else "absent"


def adopted(job: Job, image: Image, root: Path = ROOT) -> dict[str, object] | None:
    """An entry for a committed image drawn before it had one: its inputs as they were
    in the commit that last changed the image; None if git does not know the image."""
    rel = f"docs/img/{image.path}"
    log = _git(root, "log", "-1", "--format=%H", "--", rel)
    commit = log.strip() if log else ""
    if not commit:
        return None
    record = entry(job, image, root)
    if job.frozen:
        return record
    then: dict[str, str] = {}
    for name in record["inputs"]:  # type: ignore[union-attr]
        blob = _git_bytes(root, "show", f"{commit}:{name}")
        then[name] = hashlib.sha256(blob).hexdigest() if blob is not None else "absent"
    record["inputs"] = then
    record["drawn_in"] = commit
    return record


def _git(root: Path, *args: str) -> str | None:
    out = _git_bytes(root, *args)
    return None if out is None else out.decode()


def _git_bytes(root: Path, *args: str) -> bytes | None:
    done = subprocess.run(["git", "-C", str(root), *args], capture_output=True)
    return done.stdout if done.returncode == 0 else None


def read_manifest(path: Path = MANIFEST) -> dict[str, dict[str, object]]:
    if not path.is_file():
        return {}
    return json.loads(path.read_text())["images"]


def write_manifest(
    drawn: set[str], jobs: tuple[Job, ...] = JOBS, root: Path = ROOT
) -> dict[str, dict[str, object]]:
    """Rewrite the manifest: fresh entries for the images in ``drawn``, the recorded ones
    for the others (adopted from git where there is none), none for an absent image."""
    path = root / "docs" / "img" / MANIFEST.name
    old = read_manifest(path)
    images: dict[str, dict[str, object]] = {}
    for job in jobs:
        for image in job.images:
            if not (root / "docs" / "img" / image.path).is_file():
                continue
            if image.path in drawn:
                record = entry(job, image, root)
            else:
                record = old.get(image.path) or adopted(job, image, root)
            if record is not None:
                images[image.path] = record
    about = (
        "What drew each image under docs/img/: the SHA-256 of the image and of its "
        "inputs when it was drawn. Written by python docs/make_all_images.py; "
        "tests/report/test_images_current.py compares it with the files."
    )
    body = {"about": about, "images": dict(sorted(images.items()))}
    path.write_text(json.dumps(body, indent=1) + "\n")
    return images


def problems(jobs: tuple[Job, ...] = JOBS, root: Path = ROOT) -> list[str]:
    """What is not current under docs/img/, one line each naming the image and the
    command that redraws it; empty if every image is current."""
    img = root / "docs" / "img"
    manifest = read_manifest(img / MANIFEST.name)
    declared = {image.path: (job, image) for job in jobs for image in job.images}
    found: list[str] = []
    for path in sorted(p for p in img.rglob("*") if p.is_file() and p.name != MANIFEST.name):
        rel = _rel_to(path, img)
        if rel not in manifest:
            where = (
                f"run {declared[rel][0].rerun}"
                if rel in declared
                else "add it to a job in docs/make_all_images.py"
            )
            found.append(f"docs/img/{rel} is not in {MANIFEST.name}: {where}")
    for rel, record in sorted(manifest.items()):
        if rel not in declared:
            found.append(
                f"docs/img/{rel} is in {MANIFEST.name} but in no job of make_all_images.py"
            )
            continue
        job, image = declared[rel]
        if not (img / rel).is_file():
            found.append(f"docs/img/{rel} is missing: run {job.rerun}")
            continue
        if record.get("sha256") != sha256(img / rel):
            found.append(f"docs/img/{rel} differs from the image recorded: run {job.rerun}")
        if job.frozen:
            continue
        recorded = record.get("inputs", {})
        now = inputs(job, image, root)
        if sorted(recorded) != now:
            found.append(f"docs/img/{rel}: its declared inputs changed: run {job.rerun}")
            continue
        changed = [n for n in now if recorded[n] != _hash_or_absent(root / n)]
        if changed:
            found.append(f"docs/img/{rel} is stale ({', '.join(changed)} changed): run {job.rerun}")
    return found


def chosen(names: list[str]) -> list[Job]:
    """The jobs ``names`` picks (job names or image paths); all that draw, if empty."""
    if not names:
        return [job for job in JOBS if not job.frozen]
    picked: list[Job] = []
    for name in names:
        job = next((j for j in JOBS if name == j.name or name in {i.path for i in j.images}), None)
        if job is None:
            raise ValueError(f"no job or image {name!r} (jobs: {', '.join(j.name for j in JOBS)})")
        if job.frozen:
            raise ValueError(f"{name}: not redrawn ({job.frozen})")
        if job not in picked:
            picked.append(job)
    return picked


def run(job: Job) -> None:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "src"), env.get("PYTHONPATH")]))
    env.setdefault("MUJOCO_GL", "egl")
    command = [sys.executable, *job.command]
    print(f"== {job.name}: python {' '.join(job.command)}", flush=True)
    subprocess.run(command, check=True, env=env, cwd=ROOT)


def show(jobs: tuple[Job, ...] = JOBS) -> None:
    stale = {line.split()[0].rstrip(":").removeprefix("docs/img/") for line in problems(jobs)}
    for job in jobs:
        how = f"not redrawn: {job.frozen}" if job.frozen else "python " + " ".join(job.command)
        print(f"{job.name}: {how}")
        for image in job.images:
            if not (IMG / image.path).is_file():
                state = "not drawn"
            else:
                state = "NOT CURRENT" if image.path in stale else "current"
            print(f"  {image.path}  {state}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", default=[], metavar="NAME", help="jobs or images")
    parser.add_argument("--list", action="store_true", help="list the jobs and their images")
    parser.add_argument("--check", action="store_true", help="exit 1 if an image is not current")
    parser.add_argument(
        "--manifest-only", action="store_true", help="write the manifest, draw nothing"
    )
    parser.add_argument(
        "--skip-missing", action="store_true", help="skip jobs whose packages are missing"
    )
    args = parser.parse_args()
    if args.list:
        show()
        return 0
    if args.check:
        found = problems()
        print("\n".join(found) if found else "every image under docs/img/ is current")
        return 1 if found else 0
    try:
        jobs = [] if args.manifest_only else chosen(args.only)
    except ValueError as exc:
        print(f"make_all_images.py: {exc}")
        return 2
    lacking = {job.name: [n for n in job.needs if n.missing()] for job in jobs}
    lacking = {name: needs for name, needs in lacking.items() if needs}
    skipped = {name for name, needs in lacking.items() if any(n.kind == "path" for n in needs)}
    for name in skipped:
        path = next(n for n in lacking.pop(name) if n.kind == "path")
        print(f"make_all_images.py: {name} skipped: no {path.name} ({path.hint})")
    for name, needs in lacking.items():
        for need in needs:
            what = "Python package" if need.kind == "module" else "program"
            print(f"make_all_images.py: {name} needs the {what} {need.name} ({need.hint})")
    if lacking and not args.skip_missing:
        print("make_all_images.py: nothing drawn (--skip-missing draws the others)")
        return 2
    drawn: set[str] = set()
    for job in jobs:
        if job.name in lacking or job.name in skipped:
            continue
        try:
            run(job)
        except subprocess.CalledProcessError as exc:
            print(f"make_all_images.py: {job.name} failed (exit {exc.returncode})")
            write_manifest(drawn)
            return 1
        drawn |= {image.path for image in job.images}
    write_manifest(drawn)
    print(f"wrote {MANIFEST.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
