"""Real-robot runs (Sec. IX): the operator's commands, program mode, tracks.

- :mod:`~gaitopt.lab.track`: a tracker's t, x, y rows -> distance on the ideal
  straight line and time.
- :mod:`~gaitopt.lab.measurement`: a trial's result (by hand or tracked), its checks
  and its fitness.
- :mod:`~gaitopt.lab.request`: the trial asked for, and the JSON file a gait engine loads.
- :mod:`~gaitopt.lab.journal`: the lab's tables in the experiment store.
- :mod:`~gaitopt.lab.session`: start / next / record / discard / status of one run.
- :mod:`~gaitopt.lab.driver`: the :class:`RobotDriver` protocol and the simulated robot.
- :mod:`~gaitopt.lab.runner`: the unattended loop over a driver.
- :mod:`~gaitopt.lab.bridge`: the field protocol's steps (JSON bodies in, answers out),
  idempotent by trial number.
- :mod:`~gaitopt.lab.serve`: ``gaitopt robot serve``, the steps over HTTP and the
  operator page (Starlette and uvicorn, the ``[field]`` extra, imported there only).

Fig. 5 of a robot run (``gaitopt robot status --plot``) is the report's
(:mod:`gaitopt.report.robot_plot`).
"""

from gaitopt.lab.driver import DiscardTrial, RobotDriver, SimulatedRobot, load_driver
from gaitopt.lab.measurement import Measurement, RecordError, TrackedTrial
from gaitopt.lab.request import TrialRequest, read_json, write_json
from gaitopt.lab.runner import run_unattended
from gaitopt.lab.session import LabSettings, Progress, Session, SessionError
from gaitopt.lab.track import Projection, Track, TrackError, project, read_csv, write_csv

__all__ = [
    "DiscardTrial",
    "LabSettings",
    "Measurement",
    "Progress",
    "Projection",
    "RecordError",
    "RobotDriver",
    "Session",
    "SessionError",
    "SimulatedRobot",
    "Track",
    "TrackError",
    "TrackedTrial",
    "TrialRequest",
    "load_driver",
    "project",
    "read_csv",
    "read_json",
    "run_unattended",
    "write_csv",
    "write_json",
]
