"""Filming one trial tick by tick: when the filmstrip's frames are taken, the camera
following the trunk, the scene's marks (lit soles, ring labels, the trunk's path),
and each frame, written over and sent to the encoder."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np

from gaitopt.report.film_model import FilmModel, offscreen_renderer, segment_geom
from gaitopt.report.film_settings import Still, VideoSettings
from gaitopt.report.film_view import Box, CameraView, overlap, union, within_frame
from gaitopt.report.overlay import Card, Overlay, contact_state, outcome_lines

_SOLE_LIT = (1.0, 0.85, 0.1, 1.0)
_TRAIL = (1.0, 0.55, 0.1, 0.9)
_TRAIL_EVERY_S = 0.4
_UPRIGHT_RAD = 0.5  # the camera turns with the trunk's heading only while it is this upright
_REST_MPS, _REST_RADPS, _REST_FOR_S = 0.02, 0.2, 0.3  # at rest: this slow for this long
_SETTLE_MAX_S = 4.0  # a fall is filmed on until the robot rests, at most this long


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
        self._robot = robot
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
        self.end_frames: list[tuple[float, Box, Box | None]] = []
        """After the trial's end: per frame (time s, the card's box, the robot's box)."""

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
        if self.end_s is None:  # after the end the camera stays put: a still picture
            self.look_xy = self.look_xy + alpha * (xy - self.look_xy)
        if self.end_s is None and robot.torso_tilt_rad() < _UPRIGHT_RAD:
            # a tilted or fallen trunk's heading means nothing: the view stays put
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
        """Film past the trial's end with the end card beside the robot.

        Outside the trial (its result is fixed): after a fall the robot is simulated on,
        its servos holding their last command, until it lies at rest (at most
        ``_SETTLE_MAX_S``) and then ``after_end_s`` more, so that the fall is seen to
        its end and the last ``after_end_s`` show it at rest; after any other end the
        last picture is held for ``after_end_s``. The card stays in one place, beside
        every pose the robot takes in those frames.
        """
        text = outcome_lines(outcome, d_exp_m=self.d_exp_m, cut=cut)
        t_end = self.end_s = outcome.time_s
        states = self._after_states(robot, simulate=outcome.reason == "fell")
        boxes = []
        for state in states:
            self._pose(robot, state)
            boxes.append(self.robot_box(self._main_view()))
        top = self.overlay.text_top_px(2)
        card = self.overlay.place_card(
            text, union(boxes), self.video.width_px, self.video.height_px, top_px=top
        )
        for state, box in zip(states, boxes, strict=True):
            self._pose(robot, state)
            frame = self._frame(robot, state[0], card=card)
            self.end_frames.append((state[0], card.box, box))
            if self.poster is None and state[0] <= t_end:
                self.poster = frame
        if self.poster is None:
            self._pose(robot, states[0])
            self.poster = self._frame(robot, t_end, card=card, encode=False)

    def _after_states(
        self, robot: Any, *, simulate: bool
    ) -> list[tuple[float, np.ndarray, np.ndarray, np.ndarray, float]]:
        """The frames after the end: (time, qpos, qvel, camera look point, heading)."""
        data = robot.data
        t_end = self.end_s
        dt = robot.control_dt_s

        def state(t: float) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, float]:
            return (t, data.qpos.copy(), data.qvel.copy(), self.look_xy.copy(), self.heading_rad)

        states = [state(t_end)]
        next_frame = t_end + self.frame_dt_s
        hold_s = self.video.after_end_s
        ctrl = data.ctrl.copy()
        t, rest_since, stop = t_end, None, t_end + hold_s
        if simulate:
            stop = t_end + _SETTLE_MAX_S + hold_s
        k = 0
        while t + 1e-9 < stop:
            k += 1
            t = t_end + k * dt
            if simulate:
                robot.step(ctrl)
                self._follow(robot, t)
                still = (
                    float(np.linalg.norm(data.qvel[:3])) < _REST_MPS
                    and float(np.linalg.norm(data.qvel[3:6])) < _REST_RADPS
                )
                rest_since = (rest_since if rest_since is not None else t) if still else None
                if rest_since is not None and t - rest_since >= _REST_FOR_S:
                    stop = min(stop, rest_since + hold_s)
            if t + 1e-9 >= next_frame:
                next_frame += self.frame_dt_s
                states.append(state(t))
        return states

    def _pose(
        self, robot: Any, state: tuple[float, np.ndarray, np.ndarray, np.ndarray, float]
    ) -> None:
        """Put the robot and the camera back where they were at one frame after the end."""
        _, qpos, qvel, look, heading = state
        robot.data.qpos[:] = qpos
        robot.data.qvel[:] = qvel
        self.mujoco.mj_forward(robot.model, robot.data)
        self.look_xy, self.heading_rad = look.copy(), heading

    # --- where things are on screen ---

    def _main_view(self) -> CameraView:
        self._camera_at(self.camera, self.video.camera_azimuth_deg, self.video.camera_distance_m)
        return self._view(self.camera, self.video.width_px, self.video.height_px)

    def _view(self, camera: Any, width_px: int, height_px: int) -> CameraView:
        return CameraView(
            tuple(float(v) for v in camera.lookat),
            float(camera.distance),
            float(camera.azimuth),
            float(camera.elevation),
            float(self.film.model.vis.global_.fovy),
            width_px,
            height_px,
        )

    def robot_box(self, view: CameraView) -> Box | None:
        """The robot's box on screen as posed now (each of its geoms as its bounding
        sphere; the film's drawing model, posed from the robot)."""
        film = self.film
        film.sync(self._robot)
        ids = film.robot_geoms
        return view.sphere_box(film.data.geom_xpos[ids], film.model.geom_rbound[ids])

    # --- drawing ---

    def _camera_at(self, camera: Any, azimuth_deg: float, distance_m: float) -> None:
        camera.lookat[:] = (self.look_xy[0], self.look_xy[1], self.video.look_height_m)
        turn = math.degrees(self.heading_rad) if self.video.follow_heading else 0.0
        camera.azimuth = azimuth_deg + turn
        camera.distance = distance_m
        camera.elevation = self.video.camera_elevation_deg

    def _scene(self, renderer: Any, robot: Any, *, keep_clear: Sequence[Box] = ()) -> Any:
        mujoco = self.mujoco
        self.film.sync(robot)
        renderer.update_scene(self.film.data, self.camera, self.option)
        scene = renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(self.video.shadows)
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = 1
        self._light_soles(scene, robot)
        self._floor_marks(scene, keep_clear=keep_clear)
        return scene

    def _render(self, renderer: Any) -> np.ndarray:
        return renderer.render()  # the film's model has a sky: every pixel is drawn

    def _frame(
        self, robot: Any, t_s: float, *, card: Card | None = None, encode: bool = True
    ) -> np.ndarray:
        view = self._main_view()
        robot_box = self.robot_box(view)
        clear = [b for b in (robot_box, card.box if card else None) if b is not None]
        self._scene(self.renderer, robot, keep_clear=clear)
        rgb = self._render(self.renderer)
        speed = f"v = {self.speed_mps * 100:4.1f} cm/s (last 1 s)"
        if self.end_s is None or t_s <= self.end_s + 1e-9:
            clock = f"t = {t_s:5.2f} s   d = {self.distance_m:4.2f} m   {speed}"
        else:  # the trial's clock has stopped; the film's goes on
            clock = (
                f"trial over at t = {self.end_s:.2f} s, d = {self.distance_m:.2f} m"
                f"   (film +{t_s - self.end_s:.1f} s)"
            )
        frame = self.overlay.draw(
            rgb,
            [self.video.title, clock],
            corner=self.video.view,
            progress=(self.distance_m, self.d_exp_m, self.video.marks_every_m),
            card=card,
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
        self._scene(self.still_renderer, robot, keep_clear=[(0.0, 0.0, 1e9, 1e9)])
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

    def _floor_marks(self, scene: Any, *, keep_clear: Sequence[Box] = ()) -> None:
        """The rings' labels and the trunk's path (the rings are in the film's model).

        A label whose text would lie on a box of ``keep_clear`` (the robot's on screen,
        the end card's) is left out: MuJoCo draws labels over everything; so is one
        the frame's edge would cut ("fi" of "finish")."""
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
        view = self._view(self.camera, self.video.width_px, self.video.height_px)
        size = self.overlay.size
        for radius, text in texts:
            angle = bearing + 0.35 / radius
            pos = start + radius * np.array([math.cos(angle), math.sin(angle)])
            [[x, y]], _ = view.project(np.array([[pos[0], pos[1], film.floor_z(pos)]]))
            label = (x - size, y - 1.5 * size, x + 0.6 * size * len(text) + size, y + size)
            if any(overlap(label, box) for box in keep_clear) or not within_frame(
                label, self.video.width_px, self.video.height_px
            ):
                continue
            geom = self._add(scene)
            if geom is None:
                return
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
