"""A tracker's recording of one trial, and its projection onto the ideal straight walk.

Sec. IX: "the robot position is projected orthogonally onto the line representing an
ideal straight walk. The distance walked d is measured on this line."

The line. It starts at the track's first position (the robot standing at the start
line) and points along the run's *heading*: an angle in the tracker's own x-y frame,
counter-clockwise from its +x axis, fixed for the whole run (``gaitopt robot start
--heading-deg``, default 0: the robot is set down facing the tracker's +x). It is
deliberately not estimated from the track itself: a robot that veers off at the start
must not be rewarded with a line that veers with it.

The clock. The first row is the start of the trial (the gait is switched on); times
are measured from it, so absolute timestamps (Unix time) work as well as relative ones.

The distance and time (:func:`project`). With ``s(t)`` the position along the line:

- if ``s`` reaches ``d_exp``: d = d_exp and the time is the first moment it does
  (linear interpolation between the two rows around it); the rest of the track is
  ignored, as a trial ends there;
- otherwise: d = max(0, s at the last row) and the time is that of the last row
  (the robot fell, stopped, or left the tracker's area there).

Sideways motion does not count, and walking backwards counts negatively.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

TOP_SPEED_WINDOW_S = 2.0
"""Window of the top speed, as in the simulated trial (``TrialDefinition``)."""


class TrackError(ValueError):
    """A track that cannot be used; the message names the file and the row."""


@dataclass(frozen=True)
class Track:
    """Positions of the robot's trunk over one trial, in the tracker's frame.

    Attributes:
        time_s: shape (n,), strictly increasing, seconds.
        x_m, y_m: shape (n,), metres.
    """

    time_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray

    def __post_init__(self) -> None:
        check_track(self.time_s, self.x_m, self.y_m, where="track")

    @property
    def n_rows(self) -> int:
        return int(self.time_s.shape[0])


@dataclass(frozen=True)
class Projection:
    """What a track gives, measured on the ideal straight line.

    Attributes:
        distance_m: d of the fitness (see the module docstring).
        time_s: duration until d (from the first row).
        reached: d_exp was reached on the line.
        top_speed_mps: the highest speed along the line over any
            ``TOP_SPEED_WINDOW_S`` (None for a track shorter than that).
        lateral_max_m: the largest distance from the line before the end, either side.
        end_index: the last row used (the rows after reaching d_exp are not).
    """

    distance_m: float
    time_s: float
    reached: bool
    top_speed_mps: float | None
    lateral_max_m: float
    end_index: int


def check_track(time_s: np.ndarray, x_m: np.ndarray, y_m: np.ndarray, *, where: str) -> None:
    """Raise :class:`TrackError` unless the three arrays make a usable track.

    Usable: equal shapes (n,) with n >= 2, every value finite, time strictly increasing.
    Rows are named 1-based in the message (as in a file without a header).
    """
    arrays = [np.asarray(a) for a in (time_s, x_m, y_m)]
    if any(a.ndim != 1 for a in arrays) or len({a.shape for a in arrays}) != 1:
        raise TrackError(f"{where}: t, x and y must be 1-D arrays of one length")
    if arrays[0].shape[0] < 2:
        raise TrackError(f"{where}: needs at least two rows, got {arrays[0].shape[0]}")
    for name, a in zip(("t", "x", "y"), arrays, strict=True):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise TrackError(f"{where}: row {bad[0] + 1}: {name} is not a finite number")
    steps = np.diff(arrays[0])
    back = np.flatnonzero(steps <= 0.0)
    if back.size:
        i = back[0] + 1
        raise TrackError(
            f"{where}: row {i + 1}: time goes backwards or stands still "
            f"({arrays[0][i - 1]:g} s, then {arrays[0][i]:g} s); time must increase"
        )


def heading_vector(heading_deg: float) -> np.ndarray:
    """Unit vector, shape (2,), of a heading counter-clockwise from the tracker's +x."""
    if not math.isfinite(heading_deg):
        raise ValueError(f"heading must be a finite number of degrees, got {heading_deg!r}")
    a = math.radians(heading_deg)
    return np.array([math.cos(a), math.sin(a)])


def project(track: Track, *, heading_deg: float, d_exp_m: float) -> Projection:
    """Distance along the ideal straight line and time, as the module docstring says.

    Args:
        track: the trial's positions.
        heading_deg: direction of the line in the tracker's frame (deg, from +x, CCW).
        d_exp_m: the experimental distance (m), > 0.
    """
    if not (math.isfinite(d_exp_m) and d_exp_m > 0.0):
        raise ValueError(f"d_exp_m must be a positive number, got {d_exp_m!r}")
    u = heading_vector(heading_deg)
    t = track.time_s - track.time_s[0]
    dx, dy = track.x_m - track.x_m[0], track.y_m - track.y_m[0]
    along = dx * u[0] + dy * u[1]  # s = (p - p0) . u
    across = -dx * u[1] + dy * u[0]  # signed distance from the line
    hit = np.flatnonzero(along >= d_exp_m)
    if hit.size:
        j = int(hit[0])  # j >= 1 because along[0] = 0 < d_exp
        frac = (d_exp_m - along[j - 1]) / (along[j] - along[j - 1])
        time_s = float(t[j - 1] + frac * (t[j] - t[j - 1]))
        distance_m, reached, end = float(d_exp_m), True, j
    else:
        time_s = float(t[-1])
        distance_m, reached, end = max(0.0, float(along[-1])), False, len(t) - 1
    return Projection(
        distance_m=distance_m,
        time_s=time_s,
        reached=reached,
        top_speed_mps=_top_speed(t[: end + 1], along[: end + 1]),
        lateral_max_m=float(np.max(np.abs(across[: end + 1]))),
        end_index=end,
    )


def _top_speed(t: np.ndarray, along: np.ndarray) -> float | None:
    """max over t_i >= W of (s(t_i) - s(t_i - W)) / W, s interpolated linearly."""
    w = TOP_SPEED_WINDOW_S
    ends = t >= w
    if not np.any(ends):
        return None
    before = np.interp(t[ends] - w, t, along)
    return float(np.max((along[ends] - before) / w))


# --- CSV --------------------------------------------------------------------------------


COLUMNS = ("t", "x", "y")
"""The columns a track needs: time (s) and position (m) in the tracker's frame."""

MAX_CSV_BYTES = 64 << 20
"""A track is a small text file (a 100 Hz tracker writes about 2 MB an hour)."""


def _header_columns(row: list[str], where: str, line_no: int) -> tuple[int, int, int]:
    """The positions of t, x and y in a header row (names in any order, any case; each
    once, since which of two columns ``t`` holds the time cannot be told)."""
    names = [c.strip().lower() for c in row]
    missing = [c for c in COLUMNS if c not in names]
    header = ",".join(c.strip() for c in row)
    if missing:
        raise TrackError(
            f"{where}: line {line_no}: the header {header!r} "
            f"has no column {missing[0]!r}; name the columns t, x, y (any order)"
        )
    twice = [c for c in COLUMNS if names.count(c) > 1]
    if twice:
        raise TrackError(
            f"{where}: line {line_no}: the header {header!r} names column {twice[0]!r} "
            "twice; name each of t, x, y once"
        )
    t, x, y = (names.index(c) for c in COLUMNS)
    return t, x, y


def parse_csv(text: str, *, where: str = "track") -> Track:
    """Rows of time (s) and position (m), comma-separated.

    The columns are found by name: a first row of names (``t,x,y``, in any order and
    case, among other columns) says where they are. A file without a header row
    holds ``t, x, y`` in that order. Lines starting with ``#`` and blank lines are
    skipped; further columns are ignored.

    Raises:
        TrackError: with the file and line of the first problem (a header without
            one of t, x, y included).
    """
    rows: list[tuple[float, float, float]] = []
    columns: tuple[int, int, int] | None = None
    for line_no, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
            continue
        if columns is None:
            try:
                [float(c) for c in row[:3]]
                columns = (0, 1, 2)
            except ValueError:
                columns = _header_columns(row, where, line_no)
                continue
        if len(row) <= max(columns):
            raise TrackError(
                f"{where}: line {line_no}: expected {max(columns) + 1} columns "
                f"(t, x, y), got {len(row)}"
            )
        cells = [row[i] for i in columns]
        try:
            values = tuple(float(c) for c in cells)
        except ValueError:
            raise TrackError(
                f"{where}: line {line_no}: t, x and y must be numbers, got {cells}"
            ) from None
        if not all(math.isfinite(v) for v in values):
            raise TrackError(f"{where}: line {line_no}: t, x and y must be finite, got {cells}")
        if rows and values[0] <= rows[-1][0]:
            raise TrackError(
                f"{where}: line {line_no}: time goes backwards or stands still "
                f"({rows[-1][0]:g} s, then {values[0]:g} s); time must increase"
            )
        rows.append(values)
    if len(rows) < 2:
        raise TrackError(f"{where}: needs at least two rows of t, x, y, got {len(rows)}")
    a = np.array(rows)
    return Track(a[:, 0].copy(), a[:, 1].copy(), a[:, 2].copy())


def read_csv(path: Path | str) -> Track:
    """:func:`parse_csv` of a file. Raises TrackError (also for an unreadable file,
    one that is not a regular file, or one over :data:`MAX_CSV_BYTES`)."""
    path = Path(path)
    if not path.exists():
        raise TrackError(f"{path}: no such file")
    if not path.is_file():
        raise TrackError(f"{path}: not a regular file, so not a tracker's CSV file")
    size = path.stat().st_size
    if size > MAX_CSV_BYTES:
        raise TrackError(f"{path}: {size} bytes, too large for a track (at most {MAX_CSV_BYTES})")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TrackError(f"{path}: cannot read: {exc}") from None
    return parse_csv(text, where=str(path))


def format_csv(track: Track) -> str:
    """The CSV text of a track, with a ``t,x,y`` header; floats written exactly (repr)."""
    lines = ["t,x,y"]
    for t, x, y in zip(track.time_s, track.x_m, track.y_m, strict=True):
        lines.append(f"{float(t)!r},{float(x)!r},{float(y)!r}")
    return "\n".join(lines) + "\n"


def write_csv(track: Track, path: Path | str) -> None:
    """Write :func:`format_csv` to ``path``."""
    Path(path).write_text(format_csv(track), encoding="utf-8")
