"""How a trial is filmed (:class:`VideoSettings`), one frame of its filmstrip
(:class:`Still`), and the error of a film that cannot be made here."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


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
