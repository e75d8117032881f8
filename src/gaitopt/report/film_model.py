"""What the camera sees besides the robot: a drawing copy of its model with the floor's
distance rings built in, the sky, and the offscreen renderer.

The physics never sees this model; each frame poses it as the simulated robot is.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from gaitopt.report.film_settings import VideoError, VideoSettings

SKY_RGB = (150, 165, 185)
"""The background above the horizon, and the colour distant floor fades into."""
_RING = (1.0, 1.0, 1.0, 0.75)
_FINISH = (0.9, 0.1, 0.1, 1.0)
_SEGMENT_M = 0.12  # ring segments are straight strips about this long


def offscreen_renderer(model: Any, width_px: int, height_px: int) -> Any:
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


def segment_geom(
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


class FilmModel:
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
        sky = spec.add_texture()  # a flat sky: nothing is left undrawn above the horizon
        sky.name = "film_sky"
        sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
        sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_FLAT
        sky.rgb1 = sky.rgb2 = [c / 255.0 for c in SKY_RGB]
        sky.width = sky.height = 8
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
        names = robot.description  # the robot's own names of its floor and soles
        self.floor = m.geom(names.floor_geom).id
        self.robot_floor = robot.floor_geom
        self.sole_geoms = tuple(m.geom(names.sole_geoms[side]).id for side in ("left", "right"))
        self.robot_geoms = np.flatnonzero(m.geom_bodyid != 0)
        """The robot's geoms (those not on the world body: floor and marks are)."""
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
