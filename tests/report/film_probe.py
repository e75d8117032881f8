"""Films for tests/report/test_video.py, in a process of its own; prints JSON.

python film_probe.py fall OUT.mp4   # the hand-tuned gait with the widest leg swing (it falls)
python film_probe.py box            # the robot's box on screen and its pixels
"""

from __future__ import annotations

import dataclasses
import json
import sys

import numpy as np

from gaitopt.report.video import VideoSettings, render_trial, select_headless_gl


def fall(path: str) -> dict:
    from gaitopt.definition.trial import TrialDefinition
    from gaitopt.params import DEFAULTS

    video = VideoSettings(width_px=480, height_px=270, fps=10)  # the report's size
    params = dataclasses.replace(DEFAULTS, a_swing=0.25)  # falls after about 4.4 s
    made = render_trial(params, TrialDefinition(time_limit_s=8.0), 0, path, video=video)
    return {
        "reason": made.outcome.reason,
        "time_s": made.outcome.time_s,
        "frames": made.frames,
        "fps": video.fps,
        "after_end_s": video.after_end_s,
        "end_frames": [list(e) for e in made.end_frames],
    }


def box() -> dict:
    import mujoco

    from gaitopt.report.filmer import Filmer
    from gaitopt.sim.robot import SimRobot

    robot = SimRobot()
    mujoco.mj_forward(robot.model, robot.data)
    sent: list[np.ndarray] = []
    writer = type("Writer", (), {"send": lambda self, frame: sent.append(frame)})()
    filmer = Filmer(robot, VideoSettings(width_px=320, height_px=180, trail=False), 4.5, writer)
    filmer(robot, 0.0)  # the first frame makes the film's model and renderer
    found = filmer.robot_box(filmer._main_view())
    renderer = filmer.renderer
    renderer.enable_segmentation_rendering()
    filmer._scene(renderer, robot, keep_clear=[(0, 0, 1e9, 1e9)])  # the model's geoms only
    ids = renderer.render()[..., 0]
    renderer.disable_segmentation_rendering()
    ys, xs = np.nonzero(np.isin(ids, filmer.film.robot_geoms))
    filmer.close()
    return {
        "box": list(found),
        "pixels": [int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max())],
        "count": int(len(xs)),
    }


if __name__ == "__main__":
    select_headless_gl()
    result = fall(sys.argv[2]) if sys.argv[1] == "fall" else box()
    print(json.dumps(result))
