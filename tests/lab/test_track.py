"""The projection onto the ideal straight line, on tracks computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitopt.lab.track import (
    MAX_CSV_BYTES,
    Track,
    TrackError,
    format_csv,
    parse_csv,
    project,
    read_csv,
)


def track(rows: list[tuple[float, float, float]]) -> Track:
    a = np.array(rows, dtype=float)
    return Track(a[:, 0], a[:, 1], a[:, 2])


def test_straight_walk_short_of_d_exp_gives_the_last_position_and_time():
    p = project(track([(0, 0, 0), (1, 0.2, 0), (2, 0.5, 0)]), heading_deg=0, d_exp_m=3)
    assert (p.distance_m, p.time_s, p.reached) == (0.5, 2.0, False)
    assert p.lateral_max_m == 0.0
    assert p.top_speed_mps == pytest.approx(0.25)  # (0.5 - 0) / 2 s


def test_sideways_motion_does_not_count():
    # ends at (1, 1): 1 m along +x, 1 m to the left: d = 1, not sqrt(2)
    p = project(track([(0, 0, 0), (2, 0.5, 0.5), (4, 1, 1)]), heading_deg=0, d_exp_m=3)
    assert p.distance_m == pytest.approx(1.0)
    assert p.lateral_max_m == pytest.approx(1.0)


def test_line_starts_at_the_first_position_and_follows_the_heading():
    # start at (2, 1), heading 90 deg (+y): walked 1.5 m along +y, 0.3 m along +x
    p = project(track([(10, 2, 1), (12, 2.3, 2.5)]), heading_deg=90, d_exp_m=3)
    assert p.distance_m == pytest.approx(1.5)
    assert p.time_s == pytest.approx(2.0)  # times from the first row
    assert p.lateral_max_m == pytest.approx(0.3)


def test_diagonal_heading():
    # heading 45 deg; the robot walks straight along +x for 2 m: d = 2 cos 45
    p = project(track([(0, 0, 0), (4, 2, 0)]), heading_deg=45, d_exp_m=3)
    assert p.distance_m == pytest.approx(2 / math.sqrt(2))
    assert p.lateral_max_m == pytest.approx(2 / math.sqrt(2))


def test_reaching_d_exp_interpolates_the_crossing_and_ignores_the_rest():
    # along: 0, 2, 4 at t = 0, 4, 8; d_exp = 3 is crossed halfway between t = 4 and 8
    rows = [(0, 0, 0), (4, 2, 0), (8, 4, 0), (9, 4.5, 3.0)]
    p = project(track(rows), heading_deg=0, d_exp_m=3)
    assert (p.distance_m, p.reached) == (3.0, True)
    assert p.time_s == pytest.approx(6.0)
    assert p.end_index == 2
    assert p.lateral_max_m == 0.0  # the sideways jump after the crossing is not used


def test_walking_backwards_gives_zero():
    p = project(track([(0, 0, 0), (1, 0.3, 0), (2, -0.2, 0)]), heading_deg=0, d_exp_m=3)
    assert p.distance_m == 0.0
    assert p.time_s == 2.0


def test_top_speed_is_the_best_two_second_window():
    # 0.1 m/s for 4 s, then 0.3 m/s for 2 s
    rows = [(0, 0, 0), (4, 0.4, 0), (6, 1.0, 0)]
    p = project(track(rows), heading_deg=0, d_exp_m=3)
    assert p.top_speed_mps == pytest.approx(0.3)
    assert project(track([(0, 0, 0), (1, 0.1, 0)]), heading_deg=0, d_exp_m=3).top_speed_mps is None


def test_csv_with_header_comments_and_extra_columns():
    text = "# laser scanner, run 3\nt,x,y,quality\n0.0,0,0,9\n\n0.5,0.1,0.01,8\n1.0,0.2,0.0,9\n"
    t = parse_csv(text)
    assert t.n_rows == 3
    assert t.x_m.tolist() == [0.0, 0.1, 0.2]
    assert format_csv(t).splitlines()[0] == "t,x,y"
    assert parse_csv(format_csv(t)).y_m.tolist() == t.y_m.tolist()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0,0,0\n1,0.1,0\n0.5,0.2,0\n", "line 3: time goes backwards"),
        ("0,0,0\n0,0.1,0\n", "line 2: time goes backwards or stands still"),
        ("0,0,0\n1,0.1\n", "line 2: expected 3 columns"),
        ("t,x\n0,0\n1,0.1\n", "line 1: the header 't,x' has no column 'y'"),
        ("time,x,y\n0,0,0\n1,0.1,0\n", "has no column 't'"),
        ("y,t,x\n0,0\n", "line 2: expected 3 columns"),
        ("t,x,y\n0,0,0\n1,abc,0\n", "line 3: t, x and y must be numbers"),
        ("0,0,0\n1,nan,0\n", "must be finite"),
        ("t,x,y\n0,0,0\n", "at least two rows"),
        ("", "at least two rows"),
    ],
)
def test_malformed_csv_is_refused_naming_the_line(text, message):
    with pytest.raises(TrackError, match=message):
        parse_csv(text, where="run.csv")


def test_track_arrays_are_checked_too():
    with pytest.raises(TrackError, match="row 3: time goes backwards"):
        Track(np.array([0.0, 1.0, 0.5]), np.zeros(3), np.zeros(3))
    with pytest.raises(TrackError, match="one length"):
        Track(np.array([0.0, 1.0]), np.zeros(3), np.zeros(3))


def test_columns_are_found_by_their_header_names_in_any_order():
    plain = parse_csv("t,x,y\n0,0,0\n1,0.2,0.01\n2,0.5,-0.02\n")
    shuffled = parse_csv("# tracker 3\nY, quality ,T,X\n0,9,0,0\n0.01,9,1,0.2\n-0.02,8,2,0.5\n")
    for a, b in zip(
        (plain.time_s, plain.x_m, plain.y_m),
        (shuffled.time_s, shuffled.x_m, shuffled.y_m),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)


def test_a_device_or_a_huge_file_is_refused_unread(tmp_path):
    with pytest.raises(TrackError, match="not a regular file"):
        read_csv("/dev/zero")
    big = tmp_path / "big.csv"
    with open(big, "wb") as f:
        f.truncate(MAX_CSV_BYTES + 1)  # sparse: nothing is written
    with pytest.raises(TrackError, match="too large for a track"):
        read_csv(big)
