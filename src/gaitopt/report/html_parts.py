"""What every part of ``gaitopt report``'s pages shares: the report's settings, the
style sheet, and the HTML building blocks (escaped text, numbers, durations, tables,
images as data URIs or links, file names, the paper's symbols, p values)."""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gaitopt.report.video import VideoSettings

Progress = Callable[[str], None]


@dataclass(frozen=True)
class ReportSettings:
    """What ``gaitopt report`` makes.

    Attributes:
        video: how the best gait is filmed (by default the whole trial, at a size and
            rate that keep the filming to about a second per simulated second on
            software OpenGL); None: no video.
        phase_seconds: simulated seconds of the two Fig. 1 trials.
        embed: embed images and video in the page (data URIs) rather than link them.
    """

    video: VideoSettings | None = VideoSettings(width_px=480, height_px=270, fps=15.0)
    phase_seconds: float = 8.0
    embed: bool = True


CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 1.5em auto;
       padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.8em;
     border-bottom: 1px solid #ccc; } h3 { font-size: 1.0em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.6em 0; }
th, td { border: 1px solid #ccc; padding: 2px 7px; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
img { max-width: 100%; border: 1px solid #eee; } video { max-width: 100%; }
.note { color: #555; font-size: 0.85em; } .sig { font-weight: bold; }
.answer { background: #f3f6fa; border-left: 4px solid #4a78b0; padding: 0.6em 0.9em; }
pre { background: #f7f7f7; padding: 0.6em; font-size: 0.8em; overflow-x: auto; }
"""


def esc(value: Any) -> str:
    return html.escape(str(value))


def num(value: float | None, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}f}"


def duration(seconds: float | None) -> str:
    if seconds is None:
        return "–"
    seconds = max(0.0, seconds)
    h, rest = divmod(int(round(seconds)), 3600)
    m, s = divmod(rest, 60)
    return f"{h} h {m:02d} min" if h else (f"{m} min {s:02d} s" if m else f"{s} s")


def table(header: list[str], rows: list[list[str]], left: int = 1) -> str:
    """An HTML table; the first ``left`` columns are left-aligned; cells are HTML already."""
    head = "".join(
        f'<th class="l">{esc(h)}</th>' if i < left else f"<th>{esc(h)}</th>"
        for i, h in enumerate(header)
    )
    body = "".join(
        "<tr>"
        + "".join(
            f'<td class="l">{c}</td>' if i < left else f"<td>{c}</td>" for i, c in enumerate(r)
        )
        + "</tr>"
        for r in rows
    )
    return f"<table><tr>{head}</tr>{body}</table>"


def data_uri(path: Path, mime: str) -> str:
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def png_size(path: Path) -> tuple[int, int]:
    """(width, height) in pixels of a PNG file, from its header."""
    import struct

    head = path.read_bytes()[:24]
    return struct.unpack(">II", head[16:24]) if head[12:16] == b"IHDR" else (0, 0)


def img(path: Path, alt: str, embed: bool, page_dir: Path, *, scale: float = 1.0) -> str:
    """An image; ``scale`` < 1 shows it at that fraction of its pixels (the figures are
    saved at twice their layout resolution, so they stay sharp on high-density screens)."""
    src = data_uri(path, "image/png") if embed else path.relative_to(page_dir).as_posix()
    width = png_size(path)[0]
    size = f' width="{round(width * scale)}"' if width and scale != 1.0 else ""
    return f'<p><img src="{src}" alt="{esc(alt)}"{size}></p>'


def slug(name: str) -> str:
    keep = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)
    return keep.strip("._") or "run"


def symbol_html(symbol: str) -> str:
    head, sep, tail = symbol.partition("_")
    if sep:
        return f"{esc(head)}<sub>{esc(tail)}</sub>"
    head, sep, tail = symbol.partition("^")
    return f"{esc(head)}<sup>{esc(tail)}</sup>" if sep else esc(symbol)


# --- sections ------------------------------------------------------------------------------


def p_value(value: float, mark: bool = False) -> str:
    text = f"{value:.2g}" if value >= 1e-4 else f"{value:.1e}"
    return f'<span class="sig">{text}</span>' if mark and value < 0.05 else text
