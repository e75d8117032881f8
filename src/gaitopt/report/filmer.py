"""Filming one trial tick by tick: when the filmstrip's frames are taken, the camera
following the trunk, the scene's marks (lit soles, ring labels, the trunk's path),
and each frame, written over and sent to the encoder."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np

from gaitopt.report.film_model import SKY_RGB, FilmModel, offscreen_renderer, segment_geom
from gaitopt.report.film_settings import Still, VideoSettings
from gaitopt.report.overlay import Overlay, contact_state, outcome_lines

_SOLE_LIT = (1.0, 0.85, 0.1, 1.0)
_TRAIL = (1.0, 0.55, 0.1, 0.9)
_TRAIL_EVERY_S = 0.4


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


class Filmer:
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
        self.film: FilmModel | None = None  # made at the first tick, around the start
        self.renderer: Any = None
        self.still_renderer: Any = None
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = video.camera_distance_m
        self.camera.elevation = video.camera_elevation_deg
        self.option = mujoco.MjvOption()
        self.overlay = Overlay(video.height_px)
        self.still_overlay = Overlay(max(video.strip_height_px, 200))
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
        self.film = FilmModel(robot, video, self.d_exp_m, xy)
        self.renderer = offscreen_renderer(self.film.model, video.width_px, video.height_px)
        if self.still_at:
            self.still_renderer = offscreen_renderer(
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
                segment_geom(mujoco, geom, a, b, 0.007, z, _TRAIL)

    def close(self) -> None:
        for renderer in (self.renderer, self.still_renderer):
            if renderer is not None:
                renderer.close()
