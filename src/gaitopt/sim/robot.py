"""The simulated robot: MuJoCo model and data, read and driven by name.

Addresses of joints, actuators and sensors are looked up once by name when the
robot is built; the control loop then works on plain slices.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from gaitopt import physics
from gaitopt.gait.engine import Sensors
from gaitopt.gait.scalar import clamp
from gaitopt.robots import describe
from gaitopt.robots.description import SIDES, RobotDescription


@dataclass(frozen=True)
class SensorAddresses:
    """Where each named sensor's values lie in ``MjData.sensordata``."""

    gyro: slice
    fsr_left: tuple[int, int]
    fsr_right: tuple[int, int]


def _identity(targets: list[float]) -> list[float]:
    return targets


def _servo_targets(
    servo_map: tuple[tuple[int, float, float], ...] | None,
) -> Callable[[list[float]], list[float]]:
    """The function from the gait engine's targets to the servos' (one per actuator).

    The identity for a robot whose actuators are the engine's targets in order (Jupp:
    the control loop pays one call); else ``sign * target + offset`` per actuator, and
    the offset alone for an actuator that follows no target.
    """
    if servo_map is None:
        return _identity
    entries = tuple((int(i), float(s), float(o)) for i, s, o in servo_map)

    def mapped(targets: list[float]) -> list[float]:
        return [o if i < 0 else s * targets[i] + o for i, s, o in entries]

    return mapped


class SimRobot:
    """One robot's model and state, reusable across trials (see :meth:`reset`).

    Everything it knows of the robot comes from its description: the MJCF, the
    actuators in the gait engine's order, the names of sensors, bodies and geoms.

    Attributes:
        description: the robot (default: Jupp as built).
        model, data: the MuJoCo model and data.
        actuator_names: the servos, in the model's order.
        servo_targets: the engine's targets (``TARGET_ROLES`` order) -> the servos'
            (actuator order, joint angles of the model); the identity for Jupp.
    """

    def __init__(
        self,
        description: RobotDescription | None = None,
        steps_per_tick: int = physics.PHYSICS_STEPS_PER_TICK,
    ) -> None:
        robot = description if description is not None else describe()
        self.description = robot
        self.model = mujoco.MjModel.from_xml_string(robot.mjcf(steps_per_tick))
        self.data = mujoco.MjData(self.model)
        self.actuator_names = robot.actuator_names
        m = self.model
        for i, name in enumerate(self.actuator_names):
            if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name) != i:
                raise RuntimeError(f"actuator {name!r} is not at index {i} in the model")
        self.joint_qpos = np.array([m.jnt_qposadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
        self.sensors = SensorAddresses(
            gyro=self._sensor_slice(robot.gyro_sensor),
            fsr_left=tuple(m.sensor(n).adr[0] for n in robot.fsr_sensors["left"]),
            fsr_right=tuple(m.sensor(n).adr[0] for n in robot.fsr_sensors["right"]),
        )
        self.torso_id = m.body(robot.trunk_body).id
        self.pelvis_id = m.body(robot.pelvis_body).id
        self.root_qpos = m.joint(robot.root_joint).qposadr[0]
        self.root_dof = m.joint(robot.root_joint).dofadr[0]
        self.floor_geom = m.geom(robot.floor_geom).id
        self.sole_geoms = tuple(m.geom(robot.sole_geoms[side]).id for side in SIDES)
        self.sole_sites = tuple(m.site(robot.sole_sites[side]).id for side in SIDES)
        # nominal values, restored before every trial's randomisation
        self.nominal_gain = m.actuator_gainprm[:, 0].copy()
        self.nominal_bias = m.actuator_biasprm[:, :3].copy()
        self.nominal_friction = m.geom_friction.copy()
        self.nominal_floor_timeconst_s = float(m.geom_solref[self.floor_geom, 0])
        self.nominal_gravity = m.opt.gravity.copy()
        self.mass_kg = float(np.sum(m.body_mass))
        # Views into ``data`` and plain indices for the per-tick reads (``data`` lives as
        # long as the robot, so the views stay valid): no lookups, slices or numpy
        # scalars in the control loop.
        d = self.data
        # ``data.ctrl``'s memory, written by one ``struct`` call per tick: cheaper than
        # numpy's assignment of a list, which first converts it to an array
        self._ctrl_bytes = memoryview(d.ctrl).cast("B")
        self._pack_ctrl = struct.Struct(f"{m.nu}d").pack_into  # native doubles
        self._sensordata = d.sensordata
        self._badqacc = d.warning[mujoco.mjtWarning.mjWARN_BADQACC]
        self._root_linvel = d.qvel[self.root_dof : self.root_dof + 3]
        self._torso_xpos = d.xpos[self.torso_id]
        self._torso_xmat = d.xmat[self.torso_id]
        # Python ints, not numpy's int32: a list indexed with those goes through
        # ``__index__`` on every read.
        self._gyro_x = int(self.sensors.gyro.start)
        self._fsr_left = tuple(int(i) for i in self.sensors.fsr_left)
        self._fsr_right = tuple(int(i) for i in self.sensors.fsr_right)
        self.servo_targets = _servo_targets(robot.servo_map)
        self.parameters = robot.parameters()  # the gait's ranges on this robot
        self.steps_per_tick = steps_per_tick
        self.set_steps_per_tick(steps_per_tick)

    def _sensor_slice(self, name: str) -> slice:
        s = self.model.sensor(name)
        return slice(s.adr[0], s.adr[0] + s.dim[0])

    def set_steps_per_tick(self, steps_per_tick: int) -> None:
        """Simulate ``steps_per_tick`` physics steps per control tick from now on.

        The timestep becomes ``description.physics_timestep_s(steps_per_tick)``; nothing else
        of the compiled model depends on it, so this is the model compiled with that
        timestep, step for step (a test checks it).
        """
        top = physics.MAX_PHYSICS_STEPS_PER_TICK
        if isinstance(steps_per_tick, bool) or not isinstance(steps_per_tick, int | np.integer):
            raise ValueError(f"physics_steps_per_tick must be an integer, not {steps_per_tick!r}")
        if not 1 <= steps_per_tick <= top:
            raise ValueError(f"physics_steps_per_tick must be in [1, {top}], not {steps_per_tick}")
        self.steps_per_tick = int(steps_per_tick)
        self.model.opt.timestep = self.description.physics_timestep_s(self.steps_per_tick)

    @property
    def control_dt_s(self) -> float:
        """The control period (s): one 83 Hz tick, ``steps_per_tick`` physics steps."""
        return self.model.opt.timestep * self.steps_per_tick

    def reset(self, joint_targets: list[float] | np.ndarray, ground_height_m: float = 0.0) -> None:
        """Stand the robot still in the pose ``joint_targets`` with its soles on the ground.

        The soles are placed flat at ``ground_height_m`` below the standing feet; the
        pelvis height follows from the leg extension of the pose.
        """
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        targets = np.asarray(joint_targets, dtype=float)
        d.qpos[self.joint_qpos] = targets
        d.ctrl[:] = targets
        mujoco.mj_kinematics(m, d)
        sole_z = min(d.site_xpos[site][2] for site in self.sole_sites)
        d.qpos[self.root_qpos + 2] += ground_height_m - sole_z + 1e-4
        mujoco.mj_forward(m, d)

    def read(self) -> tuple[float, float, float, float]:
        """Noise-free (omega_roll, omega_pitch, heel force left, heel force right).

        Gyro signs as :class:`gaitopt.gait.engine.Sensors`: roll positive tipping left,
        pitch positive tipping backwards; saturation is the MJCF sensor cutoff.
        """
        sd = self._sensordata.tolist()  # Python floats: cheaper than numpy scalars
        g = self._gyro_x
        left_inner, left_outer = self._fsr_left
        right_inner, right_outer = self._fsr_right
        return (
            -sd[g],
            -sd[g + 1],
            sd[left_inner] + sd[left_outer],
            sd[right_inner] + sd[right_outer],
        )

    def sensors_now(self) -> Sensors:
        return Sensors(*self.read())

    def step(self, joint_targets: Sequence[float]) -> None:
        """Hold ``joint_targets`` for one control period (``steps_per_tick`` physics steps).

        ``joint_targets``: ``model.nu`` (19) floats, a list or an array, in actuator order.
        """
        self._pack_ctrl(self._ctrl_bytes, 0, *joint_targets)  # data.ctrl[:] = joint_targets
        mujoco.mj_step(self.model, self.data, self.steps_per_tick)  # nstep: positional is cheaper

    def torso_position(self) -> np.ndarray:
        """World position of the trunk body, shape (3,), metres."""
        return self._torso_xpos

    def torso_tilt_rad(self) -> float:
        """Angle between the trunk's up axis and the world's vertical."""
        up_z = self._torso_xmat.item(8)  # world z of the trunk's z axis, a Python float
        return math.acos(clamp(up_z, -1.0, 1.0))

    MAX_PLAUSIBLE_SPEED_MPS = 10.0
    """Faster than a 0.6 m robot can move, even falling (free fall from 0.6 m: 3.4 m/s)."""
    _MAX_PLAUSIBLE_SPEED_SQ = MAX_PLAUSIBLE_SPEED_MPS**2

    def is_unstable(self) -> bool:
        """The integration blew up.

        MuJoCo flags bad accelerations (and then resets the state itself); a
        simulation that diverges without that shows as an implausible trunk speed.
        """
        if self._badqacc.number > 0:
            return True
        vx, vy, vz = self._root_linvel.tolist()
        speed_sq = vx * vx + vy * vy + vz * vz
        return not speed_sq < self._MAX_PLAUSIBLE_SPEED_SQ  # NaN counts as unstable
