"""The robot on screen: a trial rendered offscreen to MP4, or shown in MuJoCo's viewer.

The trial is the same pure function as everywhere (``run_trial``). It is run twice:
once plainly, which gives the outcome and the heel strikes the filmstrip is timed
by, and once with a frame callback that renders the robot after the control ticks
that fall on the video's frame times. The two outcomes must agree to the bit (a
film that changed its trial raises). The film goes on ``after_end_s`` past the
trial's end, outside the trial and its result: after a fall the robot is simulated
on (its servos holding their last command) so that the fall is seen to its end;
after any other end the last picture is held. Those last frames say the outcome
and the fitness.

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
"""

from __future__ import annotations

import math
import os
import sys
from collections import deque
from collections.abc import Sequence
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
            relative to the point it looks at, MuJoCo's free-camera convention; the
            azimuth is relative to the robot's (smoothed) heading with
            ``follow_heading``, to the world's x axis without.
        look_height_m: height of that point above the floor.
        smoothing_s: time constant of the camera's following of the trunk.
        follow_heading: turn the camera with the trunk's heading.
        heading_smoothing_s: time constant of that turning.
        shadows: render shadows (about 2.5x slower in software OpenGL).
        marks_every_m: spacing of the distance rings around the start (0: none).
        floor_square_m: side of the floor's checker squares in the film.
        trail: draw the trunk's path on the floor.
        after_end_s: simulated seconds filmed after the trial's end, with its outcome.
        strip_frames: frames of the filmstrip, spread over one gait cycle.
        strip_width_px, strip_height_px: size of each filmstrip frame (a side view).
        title: written in the top-left corner (e.g. which gait it is).
    """

    width_px: int = 640
    height_px: int = 360
    fps: float = 30.0
    max_seconds: float | None = None
    camera_distance_m: float = 1.5
    camera_azimuth_deg: float = 135.0
    camera_elevation_deg: float = -20.0
    look_height_m: float = 0.25
    smoothing_s: float = 0.5
    follow_heading: bool = True
    heading_smoothing_s: float = 1.0
    shadows: bool = False
    marks_every_m: float = 0.5
    floor_square_m: float = 0.25
    trail: bool = True
    after_end_s: float = 1.0
    strip_frames: int = 6
    strip_width_px: int = 200
    strip_height_px: int = 280
    title: str = ""

    def check(self) -> None:
        """Raise ``ValueError`` for sizes or rates that cannot be encoded."""
        for what, w, h in (
            ("video", self.width_px, self.height_px),
            ("filmstrip frame", self.strip_width_px, self.strip_height_px),
        ):
            if not (16 <= w <= 1280 and 16 <= h <= 720):
                raise ValueError(f"{what} size {w}x{h} must be within 16x16 and 1280x720")
            if w % 2 or h % 2:
                raise ValueError(f"{what} size {w}x{h} must be even numbers")
        if not (math.isfinite(self.fps) and 1.0 <= self.fps <= 120.0):
            raise ValueError(f"frame rate must be within 1 and 120 fps, got {self.fps}")
        if self.max_seconds is not None and not (
            math.isfinite(self.max_seconds) and self.max_seconds > 0
        ):
            raise ValueError(
                f"video length must be a positive number of seconds, got {self.max_seconds}"
            )
        if not (math.isfinite(self.after_end_s) and 0.0 <= self.after_end_s <= 10.0):
            raise ValueError(f"after_end_s must be within 0 and 10 s, got {self.after_end_s}")
        if not (math.isfinite(self.floor_square_m) and self.floor_square_m > 0):
            raise ValueError(f"floor squares must be positive, got {self.floor_square_m} m")
        if self.strip_frames < 1:
            raise ValueError(f"the filmstrip needs at least one frame, got {self.strip_frames}")

    @property
    def view(self) -> str:
        """Which view the film shows, in words (written into its corner)."""
        side = "right" if math.sin(math.radians(self.camera_azimuth_deg)) > 0 else "left"
        front = "front" if math.cos(math.radians(self.camera_azimuth_deg)) < 0 else "back"
        if self.follow_heading:
            return f"camera: {front}-{side}, turning with the robot"
        return f"camera: fixed azimuth {self.camera_azimuth_deg:g} deg, following the robot"


@dataclass(frozen=True)
class Still:
    """One filmstrip frame: RGB, shape (height, width, 3), and what it shows."""

    image: np.ndarray
    time_s: float
    contact: str
    """ "left foot down", "right foot down", "both feet down" or "both feet up"."""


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
    """

    path: Path
    frames: int
    outcome: Any
    cut: bool
    stills: tuple[Still, ...]
    cycle_s: tuple[float, float] | None
    poster: np.ndarray | None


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


SKY_RGB = (150, 165, 185)
"""The background above the horizon, and the colour distant floor fades into."""
_SOLE_LIT = (1.0, 0.85, 0.1, 1.0)
_RING = (1.0, 1.0, 1.0, 0.75)
_FINISH = (0.9, 0.1, 0.1, 1.0)
_TRAIL = (1.0, 0.55, 0.1, 0.9)
_SEGMENT_M = 0.12  # ring segments are straight strips about this long
_TRAIL_EVERY_S = 0.4


def outcome_lines(outcome: Any, *, d_exp_m: float, cut: bool) -> list[str]:
    """The film's closing text: what ended the trial, and its fitness.

    Args:
        outcome: the trial's ``TrialOutcome``.
        d_exp_m: the trial's experimental distance.
        cut: the film's length, not the trial, ended it (no fitness then).
    """
    d, t = outcome.distance_m, outcome.time_s
    fitness = f"fitness f = {outcome.fitness:.3f}"
    if cut:
        return [f"FILM CUT at {t:.1f} s: {d:.2f} m so far", "the trial goes on; no fitness"]
    if outcome.reason == "reached":
        return [f"REACHED d_exp = {d_exp_m:g} m in {t:.1f} s", fitness]
    if outcome.reason == "fell":
        return [f"FELL after {t:.1f} s, {d:.2f} m from the start", fitness]
    if outcome.reason == "timeout":
        return [f"TIME LIMIT {t:.0f} s: {d:.2f} m of {d_exp_m:g} m", fitness]
    if outcome.reason == "unstable":
        return [f"SIMULATION UNSTABLE at {t:.1f} s", fitness]
    return [outcome.reason.upper(), fitness]


def contact_state(force_left_n: float, force_right_n: float, threshold_n: float) -> str:
    """Which feet the heel FSRs say are down."""
    left, right = force_left_n > threshold_n, force_right_n > threshold_n
    if left and right:
        return "both feet down"
    if left:
        return "left foot down"
    if right:
        return "right foot down"
    return "both feet up"


def gait_cycle(
    contacts: Sequence[tuple[float, int, float]], end_s: float
) -> tuple[float, float] | None:
    """One gait cycle near the middle of a trial: from a left heel strike to the next.

    Args:
        contacts: (time s, leg sign, leg phase) of the heel strikes (left: sign < 0).
        end_s: when the trial ended.

    Returns (start, end) in seconds, the cycle whose middle is nearest ``end_s / 2``;
    None with fewer than two left strikes.
    """
    left = sorted(t for t, sign, _ in contacts if sign < 0)
    cycles = list(zip(left[:-1], left[1:], strict=True))
    if not cycles:
        return None
    return min(cycles, key=lambda c: abs(0.5 * (c[0] + c[1]) - 0.5 * end_s))


def still_times(cycle: tuple[float, float] | None, end_s: float, count: int) -> list[float]:
    """When the filmstrip's ``count`` frames are taken: evenly over the cycle
    (its start included, its end left out), or over the whole trial without one."""
    if cycle is not None:
        t0, t1 = cycle
        return [t0 + k * (t1 - t0) / count for k in range(count)]
    if count == 1:
        return [0.5 * end_s]
    return [k * end_s / (count - 1) for k in range(count)]


def _renderer(model: Any, width_px: int, height_px: int) -> Any:
    import mujoco

    try:
        return mujoco.Renderer(model, height=height_px, width=width_px)
    except Exception as exc:  # every GL failure means the same to a user
        backend = os.environ.get("MUJOCO_GL", "") or "glfw (default)"
        raise VideoError(
            f"cannot render offscreen with MUJOCO_GL={backend}: {exc}. Without a display set "
            "MUJOCO_GL=egl (Debian: libegl1 libgl1) or MUJOCO_GL=osmesa (libosmesa6), with "
            "PyOpenGL, before starting (pip install 'gaitopt[report]')"
        ) from None


class _Overlay:
    """Writes text and the distance bar into a frame (Pillow's bundled font)."""

    def __init__(self, height_px: int) -> None:
        from PIL import ImageFont

        self.size = max(9, height_px // 19)
        self.font = ImageFont.load_default(size=self.size)
        self.small = ImageFont.load_default(size=max(8, int(self.size * 0.8)))
        self.big = ImageFont.load_default(size=max(10, int(self.size * 1.6)))

    def _text(self, draw: Any, xy: tuple[int, int], text: str, font: Any, **kw: Any) -> None:
        draw.text(
            xy,
            text,
            font=font,
            fill=(255, 255, 255),
            stroke_width=1 if font.size < 16 else 2,
            stroke_fill=(0, 0, 0),
            **kw,
        )

    def draw(
        self,
        frame: np.ndarray,
        lines: list[str],
        *,
        corner: str = "",
        progress: tuple[float, float, float] | None = None,
        banner: list[str] | None = None,
    ) -> np.ndarray:
        """``lines`` top left, ``corner`` bottom right, a bar of ``progress`` = (d, d_exp,
        mark spacing) along the bottom, ``banner`` large in the middle."""
        from PIL import Image, ImageDraw

        image = Image.fromarray(frame)
        draw = ImageDraw.Draw(image)
        width, height = image.size
        pad = self.size // 2
        y = pad
        for line in lines:
            if line:
                self._text(draw, (pad, y), line, self.font)
            y += int(self.size * 1.3)
        bar_top = height - pad - self.size
        if progress is not None:
            d, d_exp, every = progress
            left, right = pad, int(width * 0.6)
            fill = left + int((right - left) * min(1.0, max(0.0, d / d_exp)))
            bottom = bar_top + self.size // 2
            draw.rectangle(
                (left, bar_top, right, bottom), fill=(40, 40, 40), outline=(255, 255, 255)
            )
            if fill > left:
                draw.rectangle((left, bar_top, fill, bottom), fill=(230, 60, 40))
            if every > 0:
                for k in range(1, int(d_exp / every + 1e-9) + 1):
                    x = left + int((right - left) * k * every / d_exp)
                    draw.line((x, bar_top, x, bottom), fill=(255, 255, 255))
            self._text(
                draw, (right + pad, bar_top - 2), f"{d:.2f} m of d_exp = {d_exp:g} m", self.small
            )
        if corner:
            w = draw.textlength(corner, font=self.small)
            y_corner = bar_top - int(self.small.size * 1.5)
            self._text(draw, (int(width - pad - w), y_corner), corner, self.small)
        if banner:
            heights = [int(self.big.size * 1.35)] * len(banner)
            widths = [draw.textlength(b, font=self.big) for b in banner]
            box_w, box_h = max(widths) + 2 * pad, sum(heights) + pad
            x0, y0 = (width - box_w) / 2, height * 0.2  # above the robot
            shade = Image.new("RGBA", image.size, (0, 0, 0, 0))
            ImageDraw.Draw(shade).rectangle((x0, y0, x0 + box_w, y0 + box_h), fill=(0, 0, 0, 170))
            image = Image.alpha_composite(image.convert("RGBA"), shade).convert("RGB")
            draw = ImageDraw.Draw(image)
            yy = y0 + pad // 2
            for text, w, h in zip(banner, widths, heights, strict=True):
                self._text(draw, (int((width - w) / 2), int(yy)), text, self.big)
                yy += h
        return np.asarray(image)


def _segment_geom(
    mujoco: Any,
    geom: Any,
    a: np.ndarray,
    b: np.ndarray,
    half_width_m: float,
    z_m: float,
    rgba: tuple[float, ...],
) -> None:
    """A flat strip on the floor from ``a`` to ``b`` (xy, metres)."""
    d = b - a
    length = float(np.hypot(*d))
    c, s = (d / length) if length > 0 else (1.0, 0.0)
    rot = np.array([c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0])
    mujoco.mjv_initGeom(
        geom,
        mujoco.mjtGeom.mjGEOM_BOX,
        np.array([0.5 * length + half_width_m, half_width_m, 0.0004]),
        np.array([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), z_m]),
        rot,
        np.array(rgba, dtype=np.float32),
    )


def ring_mesh(
    radii_m: Sequence[float], half_width_m: float, height_m: float = 0.001
) -> tuple[np.ndarray, np.ndarray]:
    """Flat rings around the origin as one closed triangle mesh.

    Returns vertices, shape (4 n, 3) per ring stacked, metres, and faces, shape
    (8 n, 3) per ring, indices into them; each ring is a thin annular prism of
    straight segments about ``_SEGMENT_M`` long.
    """
    verts: list[np.ndarray] = []
    faces: list[np.ndarray] = []
    base = 0
    for radius in radii_m:
        n = max(24, int(math.ceil(2.0 * math.pi * radius / _SEGMENT_M)))
        angle = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
        c, s = np.cos(angle), np.sin(angle)
        ring = []
        for r, z in (
            (radius - half_width_m, 0.0),
            (radius + half_width_m, 0.0),
            (radius - half_width_m, height_m),
            (radius + half_width_m, height_m),
        ):
            ring.append(np.column_stack([r * c, r * s, np.full(n, z)]))
        verts.append(np.concatenate(ring))  # inner-low, outer-low, inner-top, outer-top
        k = np.arange(n)
        k1 = (k + 1) % n
        il, ol, it, ot = (base + j * n for j in range(4))
        quads = [  # (a, b, c, d) counter-clockwise seen from outside
            (it + k, ot + k, ot + k1, it + k1),  # top
            (il + k, il + k1, ol + k1, ol + k),  # bottom
            (ol + k, ol + k1, ot + k1, ot + k),  # outer side
            (il + k, it + k, it + k1, il + k1),  # inner side
        ]
        for qa, qb, qc, qd in quads:
            faces.append(np.column_stack([qa, qb, qc]))
            faces.append(np.column_stack([qa, qc, qd]))
        base += 4 * n
    return np.concatenate(verts), np.concatenate(faces)


class _FilmModel:
    """A copy of the robot's model for drawing only, with the floor's marks built in.

    The rings are two mesh geoms (one draw each, where a strip per segment costs a
    draw apiece). Each frame copies the robot's joint positions and the floor's tilt
    into it; the physics never sees this model.
    """

    def __init__(self, robot: Any, video: VideoSettings, d_exp_m: float, start_xy: np.ndarray):
        import mujoco

        self.mujoco = mujoco
        spec = mujoco.MjSpec.from_string(robot.description.mjcf(robot.steps_per_tick))
        every = video.marks_every_m
        radii = []
        if every > 0:
            radii = [k * every for k in range(1, int(math.floor(d_exp_m / every + 1e-9)) + 1)]
            radii = [r for r in radii if abs(r - d_exp_m) > 1e-6]
        marks = [("film_finish", [d_exp_m], 0.015, _FINISH)]
        if radii:
            marks.append(("film_rings", radii, 0.006, _RING))
        for name, rs, half, rgba in marks:
            verts, faces = ring_mesh(rs, half)
            mesh = spec.add_mesh()
            mesh.name = name
            mesh.uservert = verts.ravel().tolist()
            mesh.userface = faces.ravel().tolist()
            geom = spec.worldbody.add_geom()
            geom.name = name
            geom.type = mujoco.mjtGeom.mjGEOM_MESH
            geom.meshname = name
            geom.rgba = rgba
            geom.contype = geom.conaffinity = 0
            geom.pos = [float(start_xy[0]), float(start_xy[1]), 0.0002]
        start = spec.worldbody.add_geom()
        start.name = "film_start"
        start.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        start.size = [0.04, 0.0008, 0.0]
        start.rgba = _FINISH
        start.contype = start.conaffinity = 0
        start.pos = [float(start_xy[0]), float(start_xy[1]), 0.0]
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.floor = m.geom("floor").id
        self.robot_floor = robot.floor_geom
        self.sole_geoms = (m.geom("sole_left").id, m.geom("sole_right").id)
        self.marks = [m.geom(n).id for n in ("film_start", *(mark[0] for mark in marks))]
        posed = mujoco.MjData(m)
        mujoco.mj_forward(m, posed)  # where the world geoms lie on a level floor
        self.mark_pos = {g: posed.geom_xpos[g].copy() for g in self.marks}
        self.mark_xmat = {g: posed.geom_xmat[g].reshape(3, 3).copy() for g in self.marks}
        floor = m.geom(self.floor)
        if int(floor.matid[0]) >= 0:
            # a checker texture holds 2 x 2 squares; the plane is 2 * size wide
            repeat = float(floor.size[0]) / video.floor_square_m
            m.mat_texrepeat[int(floor.matid[0])] = (repeat, repeat)
        extent = float(m.stat.extent)
        m.vis.map.fogstart = 5.0 / extent  # metres from the camera, in extents
        m.vis.map.fogend = 14.0 / extent
        m.vis.rgba.fog[:] = (*(c / 255.0 for c in SKY_RGB), 1.0)
        self.floor_xmat = np.eye(3)

    def sync(self, robot: Any) -> None:
        """Pose the copy as the robot is, on the floor as the physics has it.

        The floor's pose is taken from the robot's data (what its contacts use), and
        the marks are turned with it; world-body geoms are otherwise left alone by
        MuJoCo's kinematics.
        """
        mujoco = self.mujoco
        m, d = self.model, self.data
        d.qpos[:] = robot.data.qpos
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)  # the light's pose: not part of the kinematics
        rot = robot.data.geom_xmat[self.robot_floor].reshape(3, 3)
        self.floor_xmat = rot.copy()
        d.geom_xmat[self.floor] = robot.data.geom_xmat[self.robot_floor]
        d.geom_xpos[self.floor] = robot.data.geom_xpos[self.robot_floor]
        for g in self.marks:  # the marks lie on the floor, turned with it
            d.geom_xpos[g] = rot @ self.mark_pos[g]
            d.geom_xmat[g] = (rot @ self.mark_xmat[g]).ravel()

    def floor_z(self, xy: np.ndarray) -> float:
        """Height of the floor at ``xy``, metres (the floor's plane through its origin)."""
        normal = self.floor_xmat[:, 2]
        return float(-(normal[0] * xy[0] + normal[1] * xy[1]) / normal[2])


class _Filmer:
    """The frame callback of one trial: camera, floor marks, overlay, encoder, stills."""

    def __init__(
        self,
        robot: Any,
        video: VideoSettings,
        d_exp_m: float,
        writer: Any,
        *,
        still_at_s: Sequence[float] = (),
        poster_at_s: float = 0.0,
        contact_n: float = 6.0,
    ) -> None:
        import mujoco

        self.mujoco = mujoco
        self.video = video
        self.film: _FilmModel | None = None  # made at the first tick, around the start
        self.renderer: Any = None
        self.still_renderer: Any = None
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = video.camera_distance_m
        self.camera.elevation = video.camera_elevation_deg
        self.option = mujoco.MjvOption()
        self.overlay = _Overlay(video.height_px)
        self.still_overlay = _Overlay(max(video.strip_height_px, 200))
        self.writer = writer
        self.d_exp_m = d_exp_m
        self.contact_n = contact_n
        self.frame_dt_s = 1.0 / video.fps
        self.next_frame_s = 0.0
        self.frames = 0
        self.start_xy: np.ndarray | None = None
        self.look_xy = np.zeros(2)
        self.heading_rad = 0.0  # smoothed, unwrapped
        self.last_t = 0.0
        self.history: deque[tuple[float, float, float]] = deque()  # (t, x, y), last second
        self.trail: list[np.ndarray] = []
        self.next_trail_s = 0.0
        self.still_at = list(still_at_s)
        self.stills: list[Still] = []
        self.poster_at_s = poster_at_s
        self.poster: np.ndarray | None = None
        self.distance_m = 0.0
        self.speed_mps = 0.0
        self.end_s: float | None = None

    # --- following the robot ---

    def _yaw(self, robot: Any) -> float:
        xmat = robot.data.xmat[robot.torso_id]
        return math.atan2(float(xmat[3]), float(xmat[0]))  # the trunk's x axis, from above

    def _follow(self, robot: Any, t_s: float) -> np.ndarray:
        xy = robot.torso_position()[:2].copy()
        yaw = self._yaw(robot)
        if self.start_xy is None:
            self._start(robot, xy)
            self.start_xy = xy.copy()
            self.look_xy = xy.copy()
            self.heading_rad = yaw
            self.trail.append(xy.copy())
        dt = t_s - self.last_t
        alpha = 1.0 - math.exp(-dt / self.video.smoothing_s)
        self.look_xy = self.look_xy + alpha * (xy - self.look_xy)
        turn = (yaw - self.heading_rad + math.pi) % (2.0 * math.pi) - math.pi
        self.heading_rad += (1.0 - math.exp(-dt / self.video.heading_smoothing_s)) * turn
        self.last_t = t_s
        self.history.append((t_s, float(xy[0]), float(xy[1])))
        while self.history and self.history[0][0] < t_s - 1.0:
            self.history.popleft()
        if t_s + 1e-9 >= self.next_trail_s:
            self.trail.append(xy.copy())
            self.next_trail_s += _TRAIL_EVERY_S
        return xy

    def _start(self, robot: Any, xy: np.ndarray) -> None:
        video = self.video
        self.film = _FilmModel(robot, video, self.d_exp_m, xy)
        self.renderer = _renderer(self.film.model, video.width_px, video.height_px)
        if self.still_at:
            self.still_renderer = _renderer(
                self.film.model, video.strip_width_px, video.strip_height_px
            )

    def __call__(self, robot: Any, t_s: float) -> None:
        xy = self._follow(robot, t_s)
        self.distance_m = float(np.hypot(*(xy - self.start_xy)))
        t0, x0, y0 = self.history[0]
        self.speed_mps = math.hypot(xy[0] - x0, xy[1] - y0) / (t_s - t0) if t_s > t0 else 0.0
        if self.still_at and t_s + 1e-9 >= self.still_at[0]:
            self.still_at.pop(0)
            self._still(robot, t_s)
        if t_s + 1e-9 < self.next_frame_s:
            return
        self.next_frame_s += self.frame_dt_s
        frame = self._frame(robot, t_s)
        if self.poster is None and t_s + 1e-9 >= self.poster_at_s:
            self.poster = frame

    def after_end(self, robot: Any, outcome: Any, *, cut: bool) -> None:
        """Film ``after_end_s`` more with the outcome written across the picture.

        Outside the trial (its result is fixed): after a fall the robot is simulated on,
        its servos holding their last command, so that the fall is seen to its end.
        """
        banner = outcome_lines(outcome, d_exp_m=self.d_exp_m, cut=cut)
        t_end = self.end_s = outcome.time_s
        dt = robot.control_dt_s
        ctrl = robot.data.ctrl.copy()
        # a fall is filmed to its end, the servos holding their last command; any other
        # end holds its last picture (without the gait the robot would topple over)
        hold = outcome.reason != "fell"
        self._frame(robot, t_end, banner=banner)
        self.next_frame_s = t_end + self.frame_dt_s
        for k in range(1, int(round(self.video.after_end_s / dt)) + 1):
            t = t_end + k * dt
            if not hold:
                robot.step(ctrl)
                self._follow(robot, t)
            if t + 1e-9 >= self.next_frame_s:
                self.next_frame_s += self.frame_dt_s
                self._frame(robot, t, banner=banner)
        if self.poster is None:
            self.poster = self._frame(robot, t_end, banner=banner, encode=False)

    # --- drawing ---

    def _camera_at(self, camera: Any, azimuth_deg: float, distance_m: float) -> None:
        camera.lookat[:] = (self.look_xy[0], self.look_xy[1], self.video.look_height_m)
        turn = math.degrees(self.heading_rad) if self.video.follow_heading else 0.0
        camera.azimuth = azimuth_deg + turn
        camera.distance = distance_m
        camera.elevation = self.video.camera_elevation_deg

    def _scene(self, renderer: Any, robot: Any, *, labels: bool = True) -> Any:
        mujoco = self.mujoco
        self.film.sync(robot)
        renderer.update_scene(self.film.data, self.camera, self.option)
        scene = renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(self.video.shadows)
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = 1
        self._light_soles(scene, robot)
        self._floor_marks(scene, labels=labels)
        return scene

    def _render(self, renderer: Any) -> np.ndarray:
        rgb = renderer.render()
        sky = rgb.max(axis=2) == 0  # nothing drawn there: above the horizon
        rgb[sky] = SKY_RGB
        return rgb

    def _frame(
        self, robot: Any, t_s: float, *, banner: list[str] | None = None, encode: bool = True
    ) -> np.ndarray:
        self._camera_at(self.camera, self.video.camera_azimuth_deg, self.video.camera_distance_m)
        self._scene(self.renderer, robot)
        rgb = self._render(self.renderer)
        # after the end the clock stops at the trial's end: what the trial measured
        shown_t = t_s if self.end_s is None else min(t_s, self.end_s)
        lines = [
            self.video.title,
            f"t = {shown_t:5.2f} s   d = {self.distance_m:4.2f} m   "
            f"v = {self.speed_mps * 100:4.1f} cm/s (last 1 s)",
        ]
        frame = self.overlay.draw(
            rgb,
            lines,
            corner=self.video.view,
            progress=(self.distance_m, self.d_exp_m, self.video.marks_every_m),
            banner=banner,
        )
        if encode:
            self.writer.send(np.ascontiguousarray(frame))
            self.frames += 1
        return frame

    def _still(self, robot: Any, t_s: float) -> None:
        """A side view, closer in, for the filmstrip."""
        f_left, f_right = robot.read()[2:]
        contact = contact_state(f_left, f_right, self.contact_n)
        camera = self.mujoco.MjvCamera()
        camera.type = self.mujoco.mjtCamera.mjCAMERA_FREE
        saved = self.camera
        self.camera = camera
        self._camera_at(camera, 90.0, 1.0)  # from the robot's right, level-ish
        camera.elevation = -8.0
        self._scene(self.still_renderer, robot, labels=False)
        self.camera = saved
        rgb = self._render(self.still_renderer)
        image = self.still_overlay.draw(rgb, [f"t = {t_s:.2f} s", contact])
        self.stills.append(Still(image, t_s, contact))

    def _light_soles(self, scene: Any, robot: Any) -> None:
        """Soles yellow while their heel FSRs read more than ``contact_n``."""
        mujoco = self.mujoco
        f_left, f_right = robot.read()[2:]
        lit = {
            self.film.sole_geoms[0]: f_left > self.contact_n,
            self.film.sole_geoms[1]: f_right > self.contact_n,
        }
        for i in range(scene.ngeom):
            g = scene.geoms[i]
            if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and lit.get(g.objid, False):
                g.rgba[:] = _SOLE_LIT
                g.emission = 0.5

    def _add(self, scene: Any) -> Any:
        if scene.ngeom >= scene.maxgeom:
            return None
        scene.ngeom += 1
        return scene.geoms[scene.ngeom - 1]

    def _floor_marks(self, scene: Any, *, labels: bool = True) -> None:
        """The rings' labels and the trunk's path (the rings are in the film's model)."""
        mujoco = self.mujoco
        film = self.film
        start = self.start_xy
        # labels beside the robot's way out: at its bearing from the start, to its left
        away = self.look_xy - start
        bearing = math.atan2(away[1], away[0]) if np.hypot(*away) > 0.05 else self.heading_rad
        every = self.video.marks_every_m
        texts = [(float(r), f"{r:g} m") for r in range(1, int(self.d_exp_m) + 1) if every > 0]
        texts = [lab for lab in texts if abs(lab[0] - self.d_exp_m) > 0.2]
        texts.append((self.d_exp_m, f"finish {self.d_exp_m:g} m"))
        for radius, text in texts if labels else ():
            geom = self._add(scene)
            if geom is None:
                return
            angle = bearing + 0.35 / radius
            pos = start + radius * np.array([math.cos(angle), math.sin(angle)])
            mujoco.mjv_initGeom(
                geom,
                mujoco.mjtGeom.mjGEOM_SPHERE,
                np.array([0.004, 0.0, 0.0]),
                np.array([pos[0], pos[1], film.floor_z(pos) + 0.01]),
                np.eye(3).ravel(),
                np.array([1.0, 1.0, 1.0, 0.0], dtype=np.float32),
            )
            geom.label = text
        if self.video.trail:
            for a, b in zip(self.trail[:-1], self.trail[1:], strict=True):
                geom = self._add(scene)
                if geom is None:
                    return
                z = film.floor_z(0.5 * (a + b)) + 0.0015
                _segment_geom(mujoco, geom, a, b, 0.007, z, _TRAIL)

    def close(self) -> None:
        for renderer in (self.renderer, self.still_renderer):
            if renderer is not None:
                renderer.close()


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
    robot = robot or SimRobot()
    trace = TrialTrace()
    plain = run_trial(params, settings, seed, robot=robot, trace=trace)
    cycle = gait_cycle(trace.contacts, plain.time_s)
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
    filmer = _Filmer(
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
