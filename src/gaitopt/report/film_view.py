"""Where things land in the film's picture: MuJoCo's free camera as a pinhole
projection, the robot's box on screen, and the place of the end card beside it.

Pure functions of positions and the camera; nothing here renders.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

Box = tuple[float, float, float, float]
"""(left, top, right, bottom) in pixels, y downwards."""


@dataclass(frozen=True)
class CameraView:
    """A free camera as MuJoCo places it, and the picture it makes.

    Attributes:
        lookat_m: the point looked at, world frame, shape (3,).
        distance_m: from the camera to that point.
        azimuth_deg, elevation_deg: MuJoCo's free-camera angles (elevation < 0 looks down).
        fovy_deg: the vertical field of view (the model's ``vis.global_.fovy``).
        width_px, height_px: the picture's size.
    """

    lookat_m: tuple[float, float, float]
    distance_m: float
    azimuth_deg: float
    elevation_deg: float
    fovy_deg: float
    width_px: int
    height_px: int

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The camera's position and its forward, up and right unit vectors, shape (3,)."""
        az, el = math.radians(self.azimuth_deg), math.radians(self.elevation_deg)
        forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        up = np.array([-math.sin(el) * math.cos(az), -math.sin(el) * math.sin(az), math.cos(el)])
        right = np.cross(forward, up)
        eye = np.asarray(self.lookat_m, dtype=float) - self.distance_m * forward
        return eye, forward, up, right

    def project(self, points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels of world points, shape (n, 2) as (x, y), and their depth, shape (n,) metres
        along the view (<= 0: behind the camera)."""
        eye, forward, up, right = self.axes()
        rel = np.atleast_2d(np.asarray(points_m, dtype=float)) - eye
        depth = rel @ forward
        scale = 0.5 * self.height_px / math.tan(math.radians(0.5 * self.fovy_deg))
        safe = np.where(depth > 1e-6, depth, 1e-6)
        x = 0.5 * self.width_px + scale * (rel @ right) / safe
        y = 0.5 * self.height_px - scale * (rel @ up) / safe
        return np.column_stack([x, y]), depth

    def sphere_box(self, centres_m: np.ndarray, radii_m: np.ndarray) -> Box | None:
        """The pixel box that holds spheres (``centres_m`` shape (n, 3), ``radii_m`` (n,)),
        or None where none lies in front of the camera."""
        px, depth = self.project(centres_m)
        front = depth > 1e-3
        if not front.any():
            return None
        scale = 0.5 * self.height_px / math.tan(math.radians(0.5 * self.fovy_deg))
        r_px = scale * np.asarray(radii_m, dtype=float)[front] / depth[front]
        px = px[front]
        return (
            float((px[:, 0] - r_px).min()),
            float((px[:, 1] - r_px).min()),
            float((px[:, 0] + r_px).max()),
            float((px[:, 1] + r_px).max()),
        )


def union(boxes: Sequence[Box | None]) -> Box | None:
    """The smallest box holding all the given ones (None: nothing given)."""
    real = [b for b in boxes if b is not None]
    if not real:
        return None
    return (
        min(b[0] for b in real),
        min(b[1] for b in real),
        max(b[2] for b in real),
        max(b[3] for b in real),
    )


def overlap(a: Box, b: Box) -> bool:
    """Whether two boxes share any area."""
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def within_frame(box: Box, width_px: int, height_px: int) -> bool:
    """Whether ``box`` (x0, y0, x1, y1 in pixels) lies whole inside a frame of that size."""
    return box[0] >= 0 and box[1] >= 0 and box[2] <= width_px and box[3] <= height_px


def inside(point: tuple[float, float], box: Box, margin_px: float = 0.0) -> bool:
    """Whether a pixel lies within ``box`` grown by ``margin_px``."""
    x, y = point
    return (
        box[0] - margin_px <= x <= box[2] + margin_px
        and box[1] - margin_px <= y <= box[3] + margin_px
    )
