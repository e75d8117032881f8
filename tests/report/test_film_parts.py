"""The pure parts of the film and the report's notes: no OpenGL, no encoder."""

from __future__ import annotations

import dataclasses
import math
from collections import Counter

import numpy as np
import pytest

from gaitopt.report import film_model, filmer, overlay, stats, video
from gaitopt.report.labels import shown_number
from gaitopt.sim.trial import TrialDefinition, TrialOutcome

STRIKES = [(1.0, -1, 0.0), (1.3, 1, 0.0), (1.6, -1, 0.0), (1.9, 1, 0.0), (2.2, -1, 0.0)]


def test_the_filmstrip_takes_the_cycle_nearest_the_middle():
    assert filmer.gait_cycle(STRIKES, end_s=3.0) == (1.0, 1.6)
    assert filmer.gait_cycle(STRIKES, end_s=4.0) == (1.6, 2.2)
    assert filmer.gait_cycle([(1.0, -1, 0.0), (1.3, 1, 0.0)], end_s=3.0) is None
    times = filmer.still_times((1.0, 1.6), end_s=3.0, count=3)
    assert times == pytest.approx([1.0, 1.2, 1.4])  # the next strike is the next cycle's
    assert filmer.still_times(None, end_s=3.0, count=4) == pytest.approx([0.0, 1.0, 2.0, 3.0])


def _outcome(reason: str, **kw: float) -> TrialOutcome:
    base = dict(distance_m=1.234, time_s=12.34, fell=reason == "fell", reached=False)
    base.update(kw)
    return TrialOutcome(
        reason=reason, speed_mps=0.1, top_speed_mps=0.1, fitness=0.567, seed=0, **base
    )


def _read(lines: list[str]) -> list[str]:
    return [line.replace(overlay.NBSP, " ") for line in lines]


def test_the_end_card_says_the_outcome_the_speed_and_what_the_fitness_means():
    reached = _read(
        overlay.outcome_lines(_outcome("reached", distance_m=4.5), d_exp_m=4.5, cut=False)
    )
    assert reached[0] == "REACHED the finish (4.5 m) in 12.3 s"
    assert reached[1] == "average speed 10.0 cm/s"  # speed_mps = 0.1
    assert reached[2].startswith("fitness 0.567 (higher is better; 1 or more")
    fell = _read(overlay.outcome_lines(_outcome("fell"), d_exp_m=4.5, cut=False))
    assert fell[0] == "FELL after 12.3 s, 1.23 m from the start"
    assert "below 1: it did not reach the finish" in fell[2]
    timeout = overlay.outcome_lines(_outcome("timeout"), d_exp_m=4.5, cut=False)
    assert _read(timeout)[0].startswith("TIME LIMIT")
    cut = _read(overlay.outcome_lines(_outcome("timeout"), d_exp_m=4.5, cut=True))
    assert cut[0].startswith("FILM CUT") and "no fitness" in cut[2]  # not the trial's own
    assert not any("0.567" in line for line in cut)


def test_the_end_card_goes_beside_the_robot_and_keeps_its_phrases_whole():
    ov = overlay.Overlay(270)
    lines = overlay.outcome_lines(_outcome("fell"), d_exp_m=4.5, cut=False)
    top = ov.text_top_px(2)
    for robot in [
        (200, 80, 300, 220),
        (20, 90, 120, 200),
        (330, 60, 470, 230),
        (40, 150, 440, 215),
    ]:
        card = ov.place_card(lines, robot, 480, 270, top_px=top)
        x0, y0, x1, y1 = card.box
        assert not (x0 < robot[2] and robot[0] < x1 and y0 < robot[3] and robot[1] < y1), robot
        assert 0 <= x0 < x1 <= 480 and top <= y0 < y1 <= ov.text_bottom_px(270), (robot, card)
        text = " ".join(card.lines)
        assert "1.23" + overlay.NBSP + "m" in text  # a phrase is never broken
        assert text.replace(overlay.NBSP, " ") == " ".join(_read(lines))  # nothing lost


def test_contact_is_what_the_heel_fsrs_read():
    assert overlay.contact_state(7.0, 0.0, 6.0) == "left foot down"
    assert overlay.contact_state(0.0, 7.0, 6.0) == "right foot down"
    assert overlay.contact_state(7.0, 7.0, 6.0) == "both feet down"
    assert overlay.contact_state(5.0, 5.0, 6.0) == "both feet up"


def test_the_rings_are_one_closed_mesh_at_their_radii():
    verts, faces = film_model.ring_mesh([0.5, 4.5], half_width_m=0.01)
    radius = np.hypot(verts[:, 0], verts[:, 1])
    near = np.minimum(np.abs(radius - 0.5), np.abs(radius - 4.5))
    assert np.all(near <= 0.01 + 1e-12)
    assert faces.min() == 0 and faces.max() == len(verts) - 1
    edges = Counter(
        tuple(sorted((int(a), int(b))))
        for f in faces
        for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))
    )
    assert set(edges.values()) == {2}  # every edge between two faces: closed, no holes


def test_video_settings_refuse_what_cannot_be_filmed():
    for bad in ({"strip_width_px": 15}, {"after_end_s": -1.0}, {"floor_square_m": 0.0}):
        with pytest.raises(ValueError):
            dataclasses.replace(video.VideoSettings(), **bad).check()
    assert "turning with the robot" in video.VideoSettings().view
    assert "fixed azimuth" in video.VideoSettings(follow_heading=False).view


def test_a_label_the_frames_edge_would_cut_is_not_within_it():
    from gaitopt.report.film_view import within_frame

    assert within_frame((10, 10, 100, 30), 480, 270)
    assert within_frame((0, 0, 480, 270), 480, 270)
    assert not within_frame((440, 100, 500, 120), 480, 270)  # past the right edge
    assert not within_frame((-5, 100, 40, 120), 480, 270)
    assert not within_frame((10, -3, 40, 10), 480, 270)
    assert not within_frame((10, 260, 40, 280), 480, 270)


def test_walk_title_names_what_set_changed():
    from gaitopt.cli.walk import walk_title
    from gaitopt.params import DEFAULTS, with_overrides

    assert walk_title(DEFAULTS, TrialDefinition(), 0) == "gaitopt walk: hand-tuned gait, seed 0"
    changed = with_overrides(DEFAULTS, {"psi": 1.8})
    title = walk_title(changed, TrialDefinition(phase_reset=False), 3)
    assert title == "gaitopt walk: hand-tuned gait with psi=1.8, no phase reset, seed 3"
    finer = walk_title(DEFAULTS, TrialDefinition(physics_steps_per_tick=6), 0)
    assert "physics timestep 2.008 ms" in finer


def test_walk_title_of_a_file_robot_names_its_scaled_gait_not_every_scaled_value():
    from pathlib import Path

    from gaitopt.cli.walk import walk_title
    from gaitopt.definition.robot import robot_from_file
    from gaitopt.params import scaled_defaults, with_overrides

    robot = robot_from_file(
        str(Path(__file__).resolve().parents[2] / "examples" / "robots" / "kid_big.toml")
    )
    start = scaled_defaults(robot.description().gait_scale())
    settings = TrialDefinition(robot=robot)
    title = walk_title(start, settings, 0)
    assert title == "gaitopt walk: hand-tuned gait scaled to kid-big, seed 0"
    changed = with_overrides(start, {"a_arms": 0.1}, robot.description().parameters())
    assert "scaled to kid-big with a_arms=0.1," in walk_title(changed, settings, 0)


def test_notches_only_inside_the_box_and_one_fig5_axis():
    pytest.importorskip("matplotlib")
    from gaitopt.report import figures

    assert not figures.notch_fits([1.0, 1.1, 1.2, 1.3])  # n = 4: the notch leaves the box
    many = np.random.default_rng(0).normal(1.2, 0.05, 400)
    assert figures.notch_fits(many)
    assert stats.smallest_exact_p(3, 3) == pytest.approx(0.1)
    assert stats.smallest_exact_p(5, 5) == pytest.approx(2 / math.comb(10, 5))
    assert shown_number(0) == 1


def test_fig5_shares_one_y_range_that_clips_only_outliers():
    from types import SimpleNamespace

    from gaitopt.report import figures
    from gaitopt.report.data import SearchPoint

    def run(values, reevals=()):
        points = tuple(SearchPoint(i, v, v < 1.0, (float(i),)) for i, v in enumerate(values))
        return SimpleNamespace(search={0: points}, reeval_fitness=list(reevals))

    typical = np.linspace(1.1, 1.3, 20)
    a, b = run(typical), run(list(typical) + [-50.0], reevals=[1.25])
    lo, hi = figures.fitness_limits([a, b])
    assert lo < 1.1 and hi > 1.3  # every typical value inside, with a margin
    assert lo > -50.0  # the outlier is clipped (drawn at the edge)
    assert figures.fitness_limits([a]) == figures.fitness_limits([run(typical)])


def test_a_long_title_is_wrapped_inside_the_figure():
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from gaitopt.report import figures

    long = (
        "Peers on P1 (Fig. 2's protocol): CMA-ES, Optuna TPE, Nevergrad TBPSA, "
        "and gaitopt's race-cma, with a few more words to be sure"
    )
    for width_in in (5.0, 8.0):
        fig = Figure(figsize=(width_in, 4.2), dpi=figures.DPI, layout="constrained")
        ax = fig.add_subplot()
        title = ax.set_title(figures.title_lines(long, width_in), fontsize=9)
        fig.canvas.draw()
        box, page = title.get_window_extent(), fig.bbox
        assert page.x0 <= box.x0 and box.x1 <= page.x1  # no letter cut at either edge
    assert figures.title_lines(long, 5.0).replace("\n", " ") == long  # nothing dropped
    assert figures.title_lines("Fig. 2", 5.0) == "Fig. 2"


def test_the_camera_projection_puts_the_look_point_in_the_middle():
    from gaitopt.report.film_view import CameraView

    view = CameraView((1.0, 2.0, 0.25), 1.5, 135.0, -20.0, 45.0, 480, 270)
    [[x, y]], [depth] = view.project(np.array([[1.0, 2.0, 0.25]]))
    assert (x, y) == pytest.approx((240.0, 135.0)) and depth == pytest.approx(1.5)
    [[_, y_up]], _ = view.project(np.array([[1.0, 2.0, 0.45]]))
    assert y_up < 135.0  # higher in the world: higher in the picture
    # 45 degrees of vertical view: a point tan(22.5 deg) * depth up lies at the top edge
    eye, forward, up, _ = view.axes()
    edge = eye + 2.0 * forward + 2.0 * math.tan(math.radians(22.5)) * up
    [[_, y_edge]], _ = view.project(edge[None, :])
    assert y_edge == pytest.approx(0.0, abs=1e-9)
    box = view.sphere_box(np.array([[1.0, 2.0, 0.25]]), np.array([0.1]))
    assert box[0] < 240.0 < box[2] and box[1] < 135.0 < box[3]
