"""A team's own robot: a short TOML file beside its MuJoCo model (MJCF, or a URDF
that MuJoCo compiles), read and checked here.

The file says which joint of the model plays which role of the gait engine
(``gaitopt.gait.engine.TARGET_ROLES``), with the sign and zero offset that turn the
engine's angle into the model's (``model = sign * engine + offset``), the trunk body,
and where it wants them the gyro's site, the soles' geoms and the servos' numbers.
Everything else is derived from the model (:mod:`gaitopt.robots.own_model`)::

    [robot]
    name = "kid"                 # optional; default: the file's stem
    model = "kid.xml"            # relative to this file
    trunk_body = "torso"
    imu_site = "imu"             # optional: default the model's site "imu", else the trunk
    gyro_range_radps = 5.236     # optional

    [feet]                       # optional: default each leg's lowest geom
    left = "l_sole"
    right = "r_sole"

    [servo]                      # optional: the leg servos (default Jupp's, scaled)
    stall_torque_nm = 6.0

    [joints.left]                # a name, or {joint = NAME, sign = -1, offset_rad = 0.1}
    hip_yaw = "l_hip_yaw"
    ...                          # hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll
    shoulder_pitch = "l_sho"     # arms optional: shoulder_pitch, shoulder_roll, elbow

    [joints]
    trunk_pitch = "waist"        # optional

Reading raises :class:`RobotFileError` (a ``ValueError``) with one line naming the
file and what to fix. Nothing here imports MuJoCo.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gaitopt import inputs
from gaitopt.names import unknown as unknown_name

SIDES = ("left", "right")
LEG_ROLES = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
ARM_ROLES = ("shoulder_pitch", "shoulder_roll", "elbow")
TRUNK_ROLE = "trunk_pitch"
TARGET_ROLES = (
    *(f"{role}_left" for role in LEG_ROLES),
    *(f"{role}_right" for role in LEG_ROLES),
    TRUNK_ROLE,
    *(f"{role}_left" for role in ARM_ROLES),
    *(f"{role}_right" for role in ARM_ROLES),
)
"""The gait engine's 19 targets in order (``gaitopt.gait.engine.TARGET_ROLES``, which a
test holds equal: the robots layer may not import the gait's)."""

SERVO_FIELDS = (
    "stall_torque_nm",
    "no_load_speed_radps",
    "kp_nm_per_rad",
    "armature_kgm2",
    "damping_nms",
    "frictionloss_nm",
)
"""What a ``[servo]`` or ``[arm_servo]`` table may set (``gaitopt.robots.jupp.ServoSpec``'s
numbers, without the backlash)."""

PAYLOAD_FIELD = "trunk_payload_kg"
BACKLASH_FIELD = "backlash_rad"
OVERRIDE_SERVOS = ("leg_servo", "arm_servo")
OVERRIDE_FIELDS = (
    PAYLOAD_FIELD,
    *(f"{servo}.{name}" for servo in OVERRIDE_SERVOS for name in (*SERVO_FIELDS, BACKLASH_FIELD)),
)
"""What an override of a file robot may set, named as Jupp's (``gaitopt.robots.jupp``):
a payload on the trunk (kg), and the leg servos' (the trunk's too) and arm servos'
numbers, their gear play (``leg_servo.backlash_rad``, none in the file) among them."""

_TABLES = {"robot", "feet", "servo", "arm_servo", "joints"}
_ROBOT_KEYS = {"name", "model", "trunk_body", "imu_site", "gyro_range_radps"}


class RobotFileError(ValueError):
    """A robot description that cannot be used; the message is one line."""


@dataclass(frozen=True)
class JointRole:
    """One joint of the model and the engine target it follows.

    Attributes:
        role: the engine's target (``knee_left``, ``trunk_pitch``).
        joint: the model's joint name.
        sign: +1 or -1: the model's angle turns as the engine's, or against it.
        offset_rad: the model's angle at the engine's zero.
    """

    role: str
    joint: str
    sign: float = 1.0
    offset_rad: float = 0.0

    @property
    def target_index(self) -> int:
        return TARGET_ROLES.index(self.role)


@dataclass(frozen=True)
class RobotFile:
    """A read and checked robot description (not yet its model: ``own_model.build``).

    Attributes:
        name: the robot's name.
        path: the TOML file.
        model_path: the MJCF (or URDF) file.
        trunk_body: the body whose tilt and travel the trial measures.
        imu_site: the gyro's site, or None (derived).
        feet: per side the sole geom, or None (derived).
        joints: every role the file assigns, in the engine's order.
        leg_servo, arm_servo: ``(field, value)`` pairs the file sets.
        gyro_range_radps: the gyro saturates at +- this rate.
        digest: SHA-256 of the TOML's and the model's bytes: an edited file is
            another robot.
    """

    name: str
    path: Path
    model_path: Path
    trunk_body: str
    imu_site: str | None
    feet: tuple[tuple[str, str], ...] | None
    joints: tuple[JointRole, ...]
    leg_servo: tuple[tuple[str, float], ...]
    arm_servo: tuple[tuple[str, float], ...]
    gyro_range_radps: float
    digest: str

    def role(self, role: str) -> JointRole | None:
        for j in self.joints:
            if j.role == role:
                return j
        return None


def _fail(path: Path, message: str) -> RobotFileError:
    return RobotFileError(f"{path}: {message}")


def _string(path: Path, table: str, key: str, value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise _fail(path, f"{table}.{key} must be a name (a non-empty string), got {value!r}")
    return value


def _number(path: Path, where: str, value: Any, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _fail(path, f"{where} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise _fail(path, f"{where} must be above 0, got {value!r}")
    return float(value)


def _joint(path: Path, where: str, role: str, value: Any) -> JointRole:
    if isinstance(value, str):
        return JointRole(role, _string(path, where, "joint", value))
    if not isinstance(value, dict):
        raise _fail(path, f"{where} must be a joint name or a table {{joint = NAME, sign = 1}}")
    unknown = set(value) - {"joint", "sign", "offset_rad"}
    if unknown:
        raise _fail(path, f"{where}: unknown key {sorted(unknown)[0]!r} (joint, sign, offset_rad)")
    if "joint" not in value:
        raise _fail(path, f"{where} names no joint (joint = NAME)")
    sign = value.get("sign", 1)
    if isinstance(sign, bool) or sign not in (1, -1):
        raise _fail(path, f"{where}.sign must be 1 or -1, got {sign!r}")
    offset = _number(path, f"{where}.offset_rad", value.get("offset_rad", 0.0))
    if abs(offset) > math.pi:
        raise _fail(path, f"{where}.offset_rad must be within [-pi, pi], got {offset:g}")
    return JointRole(role, _string(path, where, "joint", value["joint"]), float(sign), offset)


def _joints(path: Path, table: Any) -> tuple[JointRole, ...]:
    if not isinstance(table, dict):
        raise _fail(path, "has no [joints] table (joints.left, joints.right: the legs' roles)")
    found: dict[str, JointRole] = {}
    for key, value in table.items():
        if key in SIDES:
            if not isinstance(value, dict):
                raise _fail(path, f"joints.{key} must be a table of roles")
            for role, joint in value.items():
                if role not in LEG_ROLES + ARM_ROLES:
                    raise _fail(
                        path,
                        f"joints.{key}: unknown role {role!r}; "
                        f"known: {', '.join(LEG_ROLES + ARM_ROLES)}",
                    )
                name = f"{role}_{key}"
                found[name] = _joint(path, f"joints.{key}.{role}", name, joint)
        elif key == TRUNK_ROLE:
            found[key] = _joint(path, f"joints.{key}", key, value)
        else:
            raise _fail(path, f"joints: unknown key {key!r} (left, right, {TRUNK_ROLE})")
    for side in SIDES:
        missing = [r for r in LEG_ROLES if f"{r}_{side}" not in found]
        if len(missing) == len(LEG_ROLES):
            raise _fail(path, f"joints.{side} is missing: both legs need their six joints")
        if missing:
            raise _fail(path, f"joints.{side} lacks {', '.join(missing)} (a leg has six roles)")
    seen: dict[str, str] = {}
    for role in TARGET_ROLES:
        j = found.get(role)
        if j is None:
            continue
        if j.joint in seen:
            raise _fail(path, f"joint {j.joint!r} is given two roles: {seen[j.joint]} and {role}")
        seen[j.joint] = role
    return tuple(found[r] for r in TARGET_ROLES if r in found)


def _servo(path: Path, table: str, values: Any) -> tuple[tuple[str, float], ...]:
    if values is None:
        return ()
    if not isinstance(values, dict):
        raise _fail(path, f"[{table}] must be a table")
    out = []
    for key, value in values.items():
        if key not in SERVO_FIELDS:
            raise _fail(path, f"{table}: {unknown_name('field', key, SERVO_FIELDS)}")
        must_be_positive = key in ("stall_torque_nm", "no_load_speed_radps", "kp_nm_per_rad")
        value = _number(path, f"{table}.{key}", value, positive=must_be_positive)
        if value < 0:
            raise _fail(path, f"{table}.{key} must be >= 0, got {value:g}")
        out.append((key, value))
    return tuple(sorted(out))


def digest_of(*paths: Path) -> str:
    """SHA-256 (hex) of the files' bytes, in order."""
    h = hashlib.sha256()
    for p in paths:
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def read(path: Path | str) -> RobotFile:
    """The robot description at ``path``, checked as far as the TOML goes.

    Raises:
        RobotFileError: a missing or malformed file, an unknown table or role, a
            missing side or role, one joint given two roles, a model file that is not
            there; one line naming the file and what to fix.
    """
    path = Path(path)
    try:
        values = inputs.read_toml(path, "robot description")
    except ValueError as exc:
        raise RobotFileError(str(exc)) from None
    unknown = set(values) - _TABLES
    if unknown:
        raise _fail(path, unknown_name("table", sorted(unknown)[0], sorted(_TABLES)))
    robot = values.get("robot")
    if not isinstance(robot, dict):
        raise _fail(path, "has no [robot] table (model = FILE, trunk_body = NAME)")
    bad = set(robot) - _ROBOT_KEYS
    if bad:
        raise _fail(
            path, f"robot: unknown key {sorted(bad)[0]!r}; known: {', '.join(sorted(_ROBOT_KEYS))}"
        )
    for key in ("model", "trunk_body"):
        if key not in robot:
            raise _fail(path, f"robot.{key} is missing")
    model_path = (path.parent / _string(path, "robot", "model", robot["model"])).resolve()
    if not model_path.is_file():
        raise _fail(path, f"robot.model: no such file {model_path.name!r} beside the description")
    name = _string(path, "robot", "name", robot.get("name", path.stem))
    imu = robot.get("imu_site")
    feet = values.get("feet")
    if feet is not None:
        if not isinstance(feet, dict) or set(feet) != set(SIDES):
            raise _fail(path, "[feet] must name both soles' geoms: left = NAME, right = NAME")
        feet = tuple((s, _string(path, "feet", s, feet[s])) for s in SIDES)
        if feet[0][1] == feet[1][1]:
            raise _fail(path, f"feet: both sides name the geom {feet[0][1]!r}")
    return RobotFile(
        name=name,
        path=path,
        model_path=model_path,
        trunk_body=_string(path, "robot", "trunk_body", robot["trunk_body"]),
        imu_site=None if imu is None else _string(path, "robot", "imu_site", imu),
        feet=feet,
        joints=_joints(path, values.get("joints")),
        leg_servo=_servo(path, "servo", values.get("servo")),
        arm_servo=_servo(path, "arm_servo", values.get("arm_servo")),
        gyro_range_radps=_number(
            path, "robot.gyro_range_radps", robot.get("gyro_range_radps", 5.236), positive=True
        ),
        digest=digest_of(path, model_path),
    )


def checked_overrides(name: str, overrides: Any) -> tuple[tuple[str, float], ...]:
    """``overrides`` (``(field, value)`` pairs of :data:`OVERRIDE_FIELDS`) sorted by field.

    Raises:
        ValueError: an unknown field, or a value that is not a finite number >= 0 (a
            servo's torque, speed and gain above 0); one line naming the field.
    """
    out: dict[str, float] = {}
    for field, value in overrides:
        if field not in OVERRIDE_FIELDS:
            raise ValueError(
                f"robot {name} has no field {field!r}; known: {', '.join(OVERRIDE_FIELDS)}"
            )
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"robot field {field} must be a number, got {value!r}")
        if not math.isfinite(value) or value < 0:
            raise ValueError(f"robot field {field} must be a finite number >= 0, got {value!r}")
        if field.split(".")[-1] in ("stall_torque_nm", "no_load_speed_radps", "kp_nm_per_rad"):
            if value <= 0:
                raise ValueError(f"robot field {field} must be above 0")
        if field in out:
            raise ValueError(f"robot field {field} given twice")
        out[field] = float(value)
    return tuple(sorted(out.items()))
