"""Sizes of an archive in format versions 1 and 2, and of what else could be done.

    python bench/archive_size.py docs/data/study/fig3.jsonl.xz [--presets 8 9] [--json]

Reads the archive (any version this gaitopt reads) and writes it again, in memory,
as version 1 and as version 2 (``gaitopt.experiments.archive.write``, xz level
``XZ_PRESET``); prints their bytes and bytes per trial, each table's share of
version 2 (its lines compressed alone), and two alternatives measured on version
2's text without being a format: other xz levels (``--presets``), and the trials
table written column by column (one JSON array per column instead of one per row).
A version 1 file read back from version 2 has its timings rounded; the rest is the
same bytes as the original's version 1.
"""

from __future__ import annotations

import argparse
import json
import lzma
import sys
import tempfile
from pathlib import Path

from gaitopt.experiments import archive


def _xz(text: str, preset: int = archive.XZ_PRESET) -> int:
    return len(lzma.compress(text.encode("utf-8"), preset=preset))


def _tables(lines: list[str]) -> dict[str, list[str]]:
    """Each table's lines (its header and rows) of an archive's text."""
    heads = [i for i, line in enumerate(lines) if line.startswith('{"table"')]
    ends = [*heads[1:], len(lines) - 1]
    return {json.loads(lines[a])["table"]: lines[a:b] for a, b in zip(heads, ends, strict=True)}


def measure(path: Path, presets: list[int]) -> dict[str, object]:
    content = archive.read(path)
    trials = content.trial_count()
    with tempfile.TemporaryDirectory() as tmp:
        sizes = {v: archive.write(content, Path(tmp) / f"v{v}.jsonl.xz", version=v) for v in (1, 2)}
        text = lzma.decompress((Path(tmp) / "v2.jsonl.xz").read_bytes()).decode("utf-8")
    lines = text.splitlines(keepends=True)
    tables = _tables(lines)
    rows = [json.loads(line) for line in tables["trials"][1:]]
    columns = json.loads(tables["trials"][0])["columns"]
    by_column = "".join(
        json.dumps([r[i] for r in rows], separators=(",", ":")) + "\n" for i in range(len(columns))
    )
    others = "".join(line for name, ls in tables.items() if name != "trials" for line in ls)
    return {
        "archive": str(path),
        "trials": trials,
        "v1_bytes": sizes[1],
        "v2_bytes": sizes[2],
        "v2_over_v1": sizes[2] / sizes[1],
        "v1_bytes_per_trial": sizes[1] / trials if trials else None,
        "v2_bytes_per_trial": sizes[2] / trials if trials else None,
        "v2_text_bytes": len(text.encode("utf-8")),
        "v2_table_bytes_alone": {name: _xz("".join(ls)) for name, ls in tables.items()},
        "v2_at_preset": {p: _xz(text, p) for p in presets},
        "v2_trials_by_column": _xz(lines[0] + others + tables["trials"][0] + by_column + lines[-1]),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("archive", type=Path)
    parser.add_argument("--presets", type=int, nargs="*", default=[8, 9])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        result = measure(args.archive, args.presets)
    except archive.ArchiveError as exc:
        print(f"archive_size: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"{result['archive']}: {result['trials']} trials")
    print(f"  version 1: {result['v1_bytes']} bytes ({result['v1_bytes_per_trial']:.0f} per trial)")
    print(
        f"  version 2: {result['v2_bytes']} bytes ({result['v2_bytes_per_trial']:.0f} per trial), "
        f"{result['v2_over_v1']:.3f} of version 1; {result['v2_text_bytes']} bytes uncompressed"
    )
    for name, size in result["v2_table_bytes_alone"].items():  # type: ignore[union-attr]
        print(f"    {name}: {size} bytes compressed alone")
    for preset, size in result["v2_at_preset"].items():  # type: ignore[union-attr]
        print(f"  version 2 at xz level {preset}: {size} bytes")
    print(f"  version 2 with the trials column by column: {result['v2_trials_by_column']} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
