"""docs/real-robot.md's examples are the commands' real output, so they cannot drift.

The page is a session: its command blocks run in order in one shell, in an empty
folder, as a new user types them (section 1's installation aside: the test runs the
installed ``gaitopt``), and the block after each is compared with what they printed.
In a documented output a line ``...`` stands for any lines and ``...`` inside a line
for any text; everything else must be equal.

After a change that moves the numbers (the simulated robot, the fitness), rewrite the
page's outputs from the commands themselves and read the diff:

    GAITOPT_WRITE_DOCS=1 python -m pytest tests/lab/test_docs_examples.py
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "real-robot.md"
FENCE = re.compile(r"^```(\w*)\n(.*?)^```\n", re.S | re.M)
MARK = "@@gaitopt-docs-block@@"


@dataclass(frozen=True)
class Block:
    """A fenced block of the page: its info string, text and position in the page."""

    lang: str
    text: str
    start: int
    end: int


def blocks(page: str) -> list[Block]:
    return [Block(m.group(1), m.group(2), m.start(2), m.end(2)) for m in FENCE.finditer(page)]


def is_commands(block: Block) -> bool:
    lines = [line for line in block.text.splitlines() if line.strip()]
    return (
        block.lang == ""
        and bool(lines)
        and any(line.startswith(("gaitopt ", "printf ")) for line in lines)
        and all(not line.startswith(("trial ", "run ", "t,")) for line in lines)
    )


def is_install(block: Block) -> bool:
    return "python3 -m venv" in block.text


OWN_ENGINE = "\n## 12. "
"""Section 12 (your own walk engine) needs files and a pretend engine on a port: its
examples are checked by ``test_docs.py::test_the_own_engine_section_runs_as_written``."""


ASIDE = "<!-- aside:"
"""Written before a command block (``<!-- aside: why -->``) that shows a command on
another state of the run than the page's session has there: not run here."""


def session(page: str) -> list[tuple[Block, Block | None]]:
    """Each command block with the output block after it (None: it shows none), up to
    section 12."""
    found = [b for b in blocks(page) if OWN_ENGINE not in page[: b.start]]
    pairs = []
    for i, block in enumerate(found):
        if not is_commands(block) or is_install(block):
            continue
        before = page[found[i - 1].end if i else 0 : block.start]
        if ASIDE in before:  # an example on another state of the run than the session's
            continue
        after = found[i + 1] if i + 1 < len(found) else None
        shows = after is not None and after.lang == "" and not is_commands(after)
        output = after if shows else None
        pairs.append((block, output))
    return pairs


def driver_file(page: str) -> str:
    """The page's program-mode driver (section 11), which the session saves as my_robot.py."""
    [driver] = [b.text for b in blocks(page) if b.lang == "python" and "my_robot.py:" in b.text]
    return driver


def track_csv() -> str:
    """A tracker's track that walks straight along +x at 0.22 m/s for 15 s (25 Hz rows
    would do as well: 4 Hz keeps it short); its first rows are the page's example."""
    rows = ["t,x,y"]
    for k in range(61):
        t = 0.25 * k
        rows.append(f"{t:.2f},{0.22 * t:.3f},{0.01 * t:.3f}")
    return "\n".join(rows) + "\n"


def run_session(page: str, folder: Path) -> list[str]:
    """Run every command block in one shell in ``folder``; the output of each."""
    gaitopt = Path(sys.executable).with_name("gaitopt")
    bin_dir = folder / "bin"
    bin_dir.mkdir()
    # `gaitopt` is the installed command, running this checkout's code
    (bin_dir / "gaitopt").write_text(
        f'#!/bin/sh\nexec "{sys.executable}" -m gaitopt.cli "$@"\n'
        if not gaitopt.exists()
        else f'#!/bin/sh\nexec "{gaitopt}" "$@"\n'
    )
    (bin_dir / "gaitopt").chmod(0o755)
    work = folder / "jupp-run"
    work.mkdir()
    (work / "track.csv").write_text(track_csv())
    script = ["set -u"]
    for commands, _ in session(page):
        if "my_robot:MyRobot" in commands.text:
            script.append(f"cat > my_robot.py <<'PYEOF'\n{driver_file(page)}PYEOF")
        script.append(f"echo '{MARK}'")
        script.append(commands.text.rstrip("\n") + " 2>&1")
    src = Path(__file__).resolve().parents[2] / "src"
    env = {
        **os.environ,
        "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}",
        "PYTHONPATH": os.pathsep.join([str(src), os.environ.get("PYTHONPATH", "")]).rstrip(
            os.pathsep
        ),
        "MPLBACKEND": "Agg",
    }
    done = subprocess.run(
        ["bash", "-c", "\n".join(script)],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    outputs = done.stdout.split(MARK + "\n")[1:]
    assert len(outputs) == len(session(page))
    return outputs


def pattern(documented: str) -> re.Pattern[str]:
    parts = []
    for line in documented.splitlines():
        if line.strip() == "...":
            parts.append(r"(?:[^\n]*\n)*?")
        else:
            parts.append(".*?".join(re.escape(p) for p in line.split("...")) + r"\n")
    return re.compile("".join(parts))


def matches(documented: str, actual: str) -> bool:
    return pattern(documented).fullmatch(actual) is not None


def rewritten(documented: str, actual: str) -> str:
    """The actual output, elided where the documented one elides (head ... tail)."""
    doc, real = documented.splitlines(), actual.splitlines()
    cuts = [i for i, line in enumerate(doc) if line.strip() == "..."]
    if len(cuts) > 1:
        raise AssertionError(f"cannot rewrite a block with several '...' lines:\n{documented}")
    if cuts:
        [i] = cuts
        tail = len(doc) - i - 1
        real = real[:i] + [doc[i]] + (real[len(real) - tail :] if tail else [])
    out = []
    for d, r in zip(doc, real, strict=False):  # keep inline elisions that still match
        out.append(d if "..." in d and d.strip() != "..." and matches(d + "\n", r + "\n") else r)
    out += real[len(out) :]
    return "\n".join(out) + "\n"


def test_the_page_is_one_session_with_outputs():  # the comparison below could check nothing
    pairs = session(DOC.read_text())
    assert len(pairs) >= 10
    assert sum(output is not None for _, output in pairs) >= 10


def test_the_patterns_elide_only_what_they_say():
    assert matches("a\n...\nd\n", "a\nb\nc\nd\n") and matches("a\n...\nd\n", "a\nd\n")
    assert not matches("a\n...\nd\n", "a\nb\nc\n")
    assert matches("x {'psi': 1.6, ...}\n", "x {'psi': 1.6, 'a': 2}\n")
    assert not matches("fitness 1.426\n", "fitness 1.427\n")


@pytest.mark.skipif(shutil.which("bash") is None, reason="the page's commands are shell")
def test_every_documented_output_is_what_the_commands_print(tmp_path):
    page = DOC.read_text()
    outputs = run_session(page, tmp_path)
    pairs = session(page)
    if os.environ.get("GAITOPT_WRITE_DOCS"):
        new = page
        for (_, documented), actual in reversed(list(zip(pairs, outputs, strict=True))):
            if documented is not None:
                text = rewritten(documented.text, actual)
                new = new[: documented.start] + text + new[documented.end :]
        DOC.write_text(new)
        page = new
        pairs = session(page)
    wrong = [
        f"$ {commands.text}\n--- the page says:\n{documented.text}--- they print:\n{actual}"
        for (commands, documented), actual in zip(pairs, outputs, strict=True)
        if documented is not None and not matches(documented.text, actual)
    ]
    assert not wrong, "\n\n".join(wrong)
