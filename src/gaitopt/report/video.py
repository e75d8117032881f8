"""The robot on screen: a trial rendered offscreen to MP4, or shown in MuJoCo's viewer.

The trial is the same pure function as everywhere (``run_trial``). It is run twice:
once plainly, which gives the outcome and the heel strikes the filmstrip is timed
by, and once with a frame callback that renders the robot after the control ticks
that fall on the video's frame times. The two outcomes must agree to the bit (a
film that changed its trial raises). The film goes on past the trial's end,
outside the trial and its result: after a fall the robot is simulated on (its
servos holding their last command) until it lies at rest, and ``after_end_s`` more,
so that the fall is seen to its end;
after any other end the last picture is held. Those last frames carry the end
card beside the robot: the outcome, the average speed and the fitness in words.

What the picture shows:

- distance whatever the heading: rings around the start every ``marks_every_m``
  (labelled every metre) and a red one at d_exp, the trial's finish (it ends on
  distance from the start in any direction); a floor checkered in
  ``floor_square_m`` squares; the trunk's path drawn behind it; a bar at the bottom
  filling from the start to d_exp;
- contact: a sole turns yellow while its heel FSRs (noise-free) read more than the
  gait engine's strike threshold;
- the camera follows the trunk and, with ``follow_heading``, turns with its heading
  (both smoothed); the corner says which view it is.

Offscreen rendering needs an OpenGL without a display: EGL (Debian ``libegl1``,
``libgl1``) or OSMesa (``libosmesa6``), with PyOpenGL. MuJoCo chooses its backend
when it is first imported, from ``MUJOCO_GL``; :func:`select_headless_gl` sets it
(to ``egl``) where nothing else was chosen and there is no display, and must run
before anything imports ``mujoco``. Video encoding uses the ffmpeg that
``imageio-ffmpeg`` ships.

This module makes the film and is where its settings are imported from; its parts:
:mod:`~gaitopt.report.film_settings` (the settings, a filmstrip frame),
:mod:`~gaitopt.report.filmer` (the frame callback: camera, marks, encoder),
:mod:`~gaitopt.report.film_model` (the drawing model, its rings, the renderer),
:mod:`~gaitopt.report.overlay` (the text) and :mod:`~gaitopt.report.viewer` (MuJoCo's
interactive viewer).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt.report.film_settings import Still, VideoError, VideoSettings
from gaitopt.report.filmer import Filmer, gait_cycle, still_times

__all__ = [
    "HEADLESS_GL",
    "Still",
    "VideoError",
    "VideoResult",
    "VideoSettings",
    "has_display",
    "render_trial",
    "save_stills",
    "select_headless_gl",
]


HEADLESS_GL = ("egl", "osmesa")


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def select_headless_gl() -> str:
    """Choose an offscreen OpenGL for MuJoCo where none was chosen and no display exists.

    Returns the backend MuJoCo will use (``""`` means its default, GLFW). Call before
    the first ``import mujoco``; afterwards it only reports.
    """
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen or "mujoco" in sys.modules or has_display():
        return chosen
    os.environ["MUJOCO_GL"] = "egl"
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    return "egl"


@dataclass(frozen=True)
class VideoResult:
    """What :func:`render_trial` made.

    Attributes:
        path: the MP4 file.
        frames: how many frames it holds (those after the end included).
        outcome: the trial's outcome (cut short if ``max_seconds`` ended it).
        cut: ``max_seconds`` ended the trial before its own time limit.
        stills: the filmstrip: frames over one gait cycle in the middle of the trial
            (over the whole trial when it has no two left heel strikes).
        cycle_s: (start, end) of that cycle; None where the strip spans the trial.
        poster: the film's frame nearest the middle of the trial, RGB.
        end_frames: per frame after the trial's end (the end itself first): its time
            (s), the end card's box and the robot's box on screen ((left, top, right,
            bottom) pixels; the robot's None where it is out of view).
    """

    path: Path
    frames: int
    outcome: Any
    cut: bool
    stills: tuple[Still, ...]
    cycle_s: tuple[float, float] | None
    poster: np.ndarray | None
    end_frames: tuple[tuple[float, Any, Any], ...] = ()


DEFAULT_VIDEO = VideoSettings()
"""The film :func:`render_trial` makes unless told otherwise."""


def render_trial(
    params: Any,
    settings: Any,
    seed: int,
    path: Path | str,
    *,
    video: VideoSettings = DEFAULT_VIDEO,
    robot: Any = None,
) -> VideoResult:
    """Run one trial and film it to ``path`` (H.264 MP4 that browsers play).

    The trial is run plainly first, then filmed; the two outcomes must be the same.

    Args:
        params: ``GaitParams`` in physical units.
        settings: ``TrialDefinition``; with ``video.max_seconds`` its time limit is cut.
        seed: the trial's seed (the video shows exactly the trial of that seed).
        path: where the MP4 goes; its folder is created.
        video: frame size, rate, camera.
        robot: the ``SimRobot`` to use (default: a new one).

    Raises:
        ValueError: bad video settings.
        VideoError: no offscreen OpenGL or no encoder here.
        RuntimeError: the filmed trial's outcome differs from the plain one's.
    """
    import dataclasses

    video.check()
    select_headless_gl()
    try:
        import imageio_ffmpeg
    except ImportError:
        raise VideoError(
            "video encoding needs imageio-ffmpeg: pip install 'gaitopt[report]'"
        ) from None
    from gaitopt.gait.feedback import ContactSettings
    from gaitopt.sim.robot import SimRobot
    from gaitopt.sim.trial import TrialTrace, run_trial

    cut_at = video.max_seconds
    cut = cut_at is not None and cut_at < settings.time_limit_s
    if cut:
        settings = dataclasses.replace(settings, time_limit_s=cut_at)
    robot = robot or SimRobot(settings.robot.description())  # the trial's robot
    trace = TrialTrace()
    plain = run_trial(params, settings, seed, robot=robot, trace=trace)
    # the gait engine stamps a heel strike with its clock before the tick whose reading
    # showed it; the trial (and the film) saw that reading one control period later
    dt = robot.control_dt_s
    cycle = gait_cycle([(t + dt, sign, phi) for t, sign, phi in trace.contacts], plain.time_s)
    stills_at = still_times(cycle, plain.time_s, video.strip_frames)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    writer = imageio_ffmpeg.write_frames(
        str(path),
        (video.width_px, video.height_px),
        fps=video.fps,
        codec="libx264",
        pix_fmt_out="yuv420p",
        macro_block_size=2,
        output_params=["-movflags", "+faststart", "-crf", "26"],
        quality=None,
    )
    writer.send(None)  # start ffmpeg
    filmer = Filmer(
        robot,
        video,
        settings.d_exp_m,
        writer,
        still_at_s=stills_at,
        poster_at_s=0.5 * plain.time_s,
        contact_n=ContactSettings().strike_n,
    )
    try:
        outcome = run_trial(params, settings, seed, robot=robot, on_tick=filmer)
        if _result(outcome) != _result(plain):
            raise RuntimeError(
                f"filming changed the trial: {_result(outcome)} filmed, {_result(plain)} plain"
            )
        filmer.after_end(robot, outcome, cut=cut)
    finally:
        filmer.close()
        writer.close()
    return VideoResult(
        path,
        filmer.frames,
        outcome,
        cut,
        tuple(filmer.stills),
        cycle,
        filmer.poster,
        tuple(filmer.end_frames),
    )


def _result(outcome: Any) -> tuple[Any, ...]:
    return (outcome.reason, outcome.distance_m, outcome.time_s, outcome.fitness)


def save_stills(stills: Sequence[Still | np.ndarray], path: Path | str) -> Path:
    """The stills side by side in one PNG (a filmstrip), a thin gap between them."""
    from PIL import Image

    images = [s.image if isinstance(s, Still) else s for s in stills]
    if not images:
        raise ValueError("no frames to save")
    height = max(i.shape[0] for i in images)
    gap = np.full((height, 4, 3), 255, dtype=np.uint8)
    parts: list[np.ndarray] = []
    for i, image in enumerate(images):
        if i:
            parts.append(gap)
        parts.append(image)
    strip = np.concatenate(parts, axis=1)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(strip).save(path)
    return path
