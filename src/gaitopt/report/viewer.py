"""A trial in MuJoCo's interactive (passive) viewer, in real time, on a display."""

from __future__ import annotations

import os
import sys
from typing import Any

from gaitopt.report.film_settings import VideoError
from gaitopt.report.video import HEADLESS_GL, has_display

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

    robot = SimRobot(settings.robot.description())  # the trial's robot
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
