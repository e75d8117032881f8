"""The robot on screen: a trial rendered offscreen to MP4, or shown in MuJoCo's viewer.

The trial is the same pure function as everywhere (``run_trial``); a frame callback
renders the robot after the control ticks that fall on the video's frame times.
The camera follows the trunk (smoothed, so that the sway of a step does not shake
the picture); lines on the floor mark every half metre and the finish at d_exp;
time, distance and speed are written into each frame.

Offscreen rendering needs an OpenGL without a display: EGL (Debian ``libegl1``,
``libgl1``) or OSMesa (``libosmesa6``), with PyOpenGL. MuJoCo chooses its backend
when it is first imported, from ``MUJOCO_GL``; :func:`select_headless_gl` sets it
(to ``egl``) where nothing else was chosen and there is no display, and must run
before anything imports ``mujoco``. Video encoding uses the ffmpeg that
``imageio-ffmpeg`` ships.
"""

from __future__ import annotations

import math
import os
import sys
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

HEADLESS_GL = ("egl", "osmesa")


class VideoError(RuntimeError):
    """A video cannot be made here; the message says why and what to install."""


@dataclass(frozen=True)
class VideoSettings:
    """How a trial is filmed.

    Attributes:
        width_px, height_px: frame size (even numbers; at most the model's offscreen
            buffer, 1280 x 720).
        fps: frames per second of simulated time (the video plays in real time).
        max_seconds: stop filming (and the trial) after this much simulated time;
            None films the whole trial.
        camera_distance_m, camera_azimuth_deg, camera_elevation_deg: the camera
            relative to the point it looks at, MuJoCo's free-camera convention.
        look_height_m: height of that point above the floor.
        smoothing_s: time constant of the camera's following of the trunk.
        shadows: render shadows (about 2.5x slower in software OpenGL).
        marks_every_m: spacing of the distance lines on the floor (0: none).
        title: written in the top-left corner (e.g. which gait it is).
    """

    width_px: int = 640
    height_px: int = 360
    fps: float = 30.0
    max_seconds: float | None = None
    camera_distance_m: float = 1.4
    camera_azimuth_deg: float = 135.0
    camera_elevation_deg: float = -15.0
    look_height_m: float = 0.25
    smoothing_s: float = 0.5
    shadows: bool = False
    marks_every_m: float = 0.5
    title: str = ""

    def check(self) -> None:
        """Raise ``ValueError`` for sizes or rates that cannot be encoded."""
        if not (16 <= self.width_px <= 1280 and 16 <= self.height_px <= 720):
            raise ValueError(
                f"video size {self.width_px}x{self.height_px} must be within 16x16 and 1280x720"
            )
        if self.width_px % 2 or self.height_px % 2:
            raise ValueError(f"video size {self.width_px}x{self.height_px} must be even numbers")
        if not (math.isfinite(self.fps) and 1.0 <= self.fps <= 120.0):
            raise ValueError(f"frame rate must be within 1 and 120 fps, got {self.fps}")
        if self.max_seconds is not None and not (
            math.isfinite(self.max_seconds) and self.max_seconds > 0
        ):
            raise ValueError(
                f"video length must be a positive number of seconds, got {self.max_seconds}"
            )


@dataclass(frozen=True)
class VideoResult:
    """What :func:`render_trial` made.

    Attributes:
        path: the MP4 file.
        frames: how many frames it holds.
        outcome: the trial's outcome (cut short if ``max_seconds`` ended it).
        stills: a few frames (RGB, shape (height, width, 3)) spread over the clip.
    """

    path: Path
    frames: int
    outcome: Any
    stills: tuple[np.ndarray, ...]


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


def _renderer(model: Any, video: VideoSettings) -> Any:
    import mujoco

    try:
        return mujoco.Renderer(model, height=video.height_px, width=video.width_px)
    except Exception as exc:  # every GL failure means the same to a user
        backend = os.environ.get("MUJOCO_GL", "") or "glfw (default)"
        raise VideoError(
            f"cannot render offscreen with MUJOCO_GL={backend}: {exc}. Without a display set "
            "MUJOCO_GL=egl (Debian: libegl1 libgl1) or MUJOCO_GL=osmesa (libosmesa6), with "
            "PyOpenGL, before starting (pip install 'gaitopt[report]')"
        ) from None


class _Overlay:
    """Writes lines of text into a frame (Pillow's bundled font)."""

    def __init__(self, height_px: int) -> None:
        from PIL import ImageFont

        self.size = max(10, height_px // 22)
        self.font = ImageFont.load_default(size=self.size)

    def draw(self, frame: np.ndarray, lines: list[str]) -> np.ndarray:
        from PIL import Image, ImageDraw

        image = Image.fromarray(frame)
        draw = ImageDraw.Draw(image)
        y = self.size // 2
        for line in lines:
            if line:
                draw.text(
                    (self.size // 2, y),
                    line,
                    font=self.font,
                    fill=(255, 255, 255),
                    stroke_width=2,
                    stroke_fill=(0, 0, 0),
                )
            y += int(self.size * 1.3)
        return np.asarray(image)


class _Filmer:
    """The frame callback of one trial: camera, floor marks, overlay, encoder."""

    def __init__(
        self, robot: Any, video: VideoSettings, path: Path, d_exp_m: float, writer: Any
    ) -> None:
        import mujoco

        self.mujoco = mujoco
        self.video = video
        self.renderer = _renderer(robot.model, video)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = video.camera_distance_m
        self.camera.azimuth = video.camera_azimuth_deg
        self.camera.elevation = video.camera_elevation_deg
        self.option = mujoco.MjvOption()
        self.overlay = _Overlay(video.height_px)
        self.writer = writer
        self.path = path
        self.d_exp_m = d_exp_m
        self.frame_dt_s = 1.0 / video.fps
        self.next_frame_s = 0.0
        self.frames = 0
        self.start_xy: np.ndarray | None = None
        self.look_xy: np.ndarray | None = None
        self.last_t = 0.0
        self.history: deque[tuple[float, float, float]] = deque()  # (t, x, y), last second
        self.kept: list[tuple[float, np.ndarray]] = []
        self.stride = 1

    def __call__(self, robot: Any, t_s: float) -> None:
        xy = robot.torso_position()[:2].copy()
        if self.start_xy is None:
            self.start_xy = xy.copy()
            self.look_xy = xy.copy()
        # exponential smoothing of the point the camera looks at
        alpha = 1.0 - math.exp(-(t_s - self.last_t) / self.video.smoothing_s)
        self.look_xy = self.look_xy + alpha * (xy - self.look_xy)
        self.last_t = t_s
        self.history.append((t_s, float(xy[0]), float(xy[1])))
        while self.history and self.history[0][0] < t_s - 1.0:
            self.history.popleft()
        if t_s + 1e-9 < self.next_frame_s:
            return
        self.next_frame_s += self.frame_dt_s
        self._frame(robot, t_s, xy)

    def _frame(self, robot: Any, t_s: float, xy: np.ndarray) -> None:
        mujoco = self.mujoco
        self.camera.lookat[:] = (self.look_xy[0], self.look_xy[1], self.video.look_height_m)
        self.renderer.update_scene(robot.data, self.camera, self.option)
        scene = self.renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(self.video.shadows)
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self._floor_marks(scene)
        rgb = self.renderer.render()
        distance = float(np.hypot(*(xy - self.start_xy)))
        t0, x0, y0 = self.history[0]
        speed = math.hypot(xy[0] - x0, xy[1] - y0) / (t_s - t0) if t_s > t0 else 0.0
        lines = [
            self.video.title,
            f"t = {t_s:5.2f} s   d = {distance:4.2f} m   v = {speed * 100:4.1f} cm/s (last 1 s)",
        ]
        frame = self.overlay.draw(rgb, lines)
        self.writer.send(np.ascontiguousarray(frame))
        # keep every stride-th frame for the stills, at most 64, evenly over the clip
        if self.frames % self.stride == 0:
            self.kept.append((t_s, frame))
            if len(self.kept) > 64:
                self.kept = self.kept[::2]
                self.stride *= 2
        self.frames += 1

    def _floor_marks(self, scene: Any) -> None:
        """Thin lines across the path every ``marks_every_m`` and a red one at d_exp."""
        mujoco = self.mujoco
        if self.video.marks_every_m <= 0:
            return
        x0, y0 = self.start_xy
        n = int(math.floor(self.d_exp_m / self.video.marks_every_m + 1e-9))
        marks = [(i * self.video.marks_every_m, (1.0, 1.0, 1.0, 0.6)) for i in range(n + 1)]
        marks.append((self.d_exp_m, (0.9, 0.1, 0.1, 0.9)))
        for dx, rgba in marks:
            if scene.ngeom >= scene.maxgeom:
                return
            mujoco.mjv_initGeom(
                scene.geoms[scene.ngeom],
                mujoco.mjtGeom.mjGEOM_BOX,
                np.array([0.006, 0.35, 0.0005]),
                np.array([x0 + dx, y0, 0.0005]),
                np.eye(3).ravel(),
                np.array(rgba, dtype=np.float32),
            )
            scene.ngeom += 1

    def stills(self, count: int = 4) -> tuple[np.ndarray, ...]:
        if not self.kept:
            return ()
        picks = np.linspace(0, len(self.kept) - 1, min(count, len(self.kept))).round()
        return tuple(self.kept[int(i)][1] for i in picks)

    def close(self) -> None:
        self.renderer.close()


def render_trial(
    params: Any,
    settings: Any,
    seed: int,
    path: Path | str,
    *,
    video: VideoSettings = VideoSettings(),
    robot: Any = None,
) -> VideoResult:
    """Run one trial and film it to ``path`` (H.264 MP4 that browsers play).

    Args:
        params: ``GaitParams`` in physical units.
        settings: ``TrialSettings``; with ``video.max_seconds`` its time limit is cut.
        seed: the trial's seed (the video shows exactly the trial of that seed).
        path: where the MP4 goes; its folder is created.
        video: frame size, rate, camera.
        robot: the ``SimRobot`` to use (default: a new one).

    Raises:
        ValueError: bad video settings.
        VideoError: no offscreen OpenGL or no encoder here.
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
    from gaitopt.sim.robot import SimRobot
    from gaitopt.sim.trial import run_trial

    if video.max_seconds is not None and video.max_seconds < settings.time_limit_s:
        settings = dataclasses.replace(settings, time_limit_s=video.max_seconds)
    robot = robot or SimRobot()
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
    filmer = _Filmer(robot, video, path, settings.d_exp_m, writer)
    try:
        outcome = run_trial(params, settings, seed, robot=robot, on_tick=filmer)
    finally:
        filmer.close()
        writer.close()
    return VideoResult(path, filmer.frames, outcome, filmer.stills())


def save_stills(stills: tuple[np.ndarray, ...], path: Path | str) -> Path:
    """The stills side by side in one PNG (a filmstrip)."""
    from PIL import Image

    if not stills:
        raise ValueError("no frames to save")
    strip = np.concatenate(stills, axis=1)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(strip).save(path)
    return path


VIEWER_OPENED = False
"""True once MuJoCo's viewer window has opened in this process."""


def show_trial(params: Any, settings: Any, seed: int, *, real_time: bool = True) -> Any:
    """Run one trial in MuJoCo's interactive (passive) viewer; returns its outcome.

    Raises:
        VideoError: there is no display to open a window on.
    """
    import time

    if sys.platform.startswith("linux") and not has_display():
        raise VideoError(
            "--viewer needs a display and none is set ($DISPLAY and $WAYLAND_DISPLAY are "
            "empty); use --video FILE.mp4 to render offscreen instead"
        )
    if os.environ.get("MUJOCO_GL", "").lower() in HEADLESS_GL:
        raise VideoError(
            f"--viewer needs a window but MUJOCO_GL={os.environ['MUJOCO_GL']} renders "
            "offscreen only; unset MUJOCO_GL"
        )
    import mujoco.viewer

    from gaitopt.sim.robot import SimRobot
    from gaitopt.sim.trial import run_trial

    robot = SimRobot()
    try:
        handle = mujoco.viewer.launch_passive(robot.model, robot.data)
    except Exception as exc:  # a window that cannot open, for any reason
        raise VideoError(f"cannot open MuJoCo's viewer: {exc}") from None
    global VIEWER_OPENED
    VIEWER_OPENED = True
    wall_start = time.perf_counter()

    def sync(_robot: Any, t_s: float) -> None:
        if not handle.is_running():
            raise KeyboardInterrupt
        handle.sync()
        if real_time:
            ahead = t_s - (time.perf_counter() - wall_start)
            if ahead > 0:
                time.sleep(ahead)

    with handle:
        return run_trial(params, settings, seed, robot=robot, on_tick=sync)
