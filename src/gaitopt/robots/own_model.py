"""A team's model made walkable: what gaitopt adds to it, and what it reads off it.

:func:`build` takes a read description (:class:`gaitopt.robots.own.RobotFile`),
compiles the team's model with MuJoCo's model editor and adds what the walk needs
and the model lacks:

- a free joint at the root body (unless it has one), a floor plane (unless the world
  has a plane), a light;
- a position servo on every joint with a role (the model's own actuators are
  replaced), with the ``[servo]`` numbers (default: Jupp's, scaled by the robot's
  mass times leg length), the joint's range as the servo's limits, and the
  servo's rotor inertia and friction on the joint where the model gives none; a
  servo holding its zero on every other hinge or slide joint;
- a gyro on the declared site (default: the model's site ``imu``, else the trunk
  body's origin), with the gyro's range as its cutoff;
- under each sole geom (declared, or each leg's lowest geom), two heel force sensors
  at the heel's corners and a site at the sole's centre.

A robot variant (``overrides``, :data:`gaitopt.robots.own.OVERRIDE_FIELDS`) changes
the servos' numbers, adds a payload on the trunk (a body welded to it at the trunk's
centre of mass, touching nothing) and gives the servos gear play (a passive hinge
on the servo's axis right after its joint, free within +- half the play, as Jupp's).

Leg lengths (hip pitch axis to knee axis to ankle pitch axis), the hips' distance
and the mass come from the compiled model at the engine's zero pose (every role
joint at its offset), which must be the robot standing straight with its soles flat.
Errors are :class:`~gaitopt.robots.own.RobotFileError`, one line each.

The module is a little over 600 lines because it is one concept, the compiled model
of a description: every addition and a variant's changes are edits of the same model
spec, in an order that matters (a variant's gear play rewrites the finished model's
text, after the servos are added), each a short function.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitopt.physics import PHYSICS_STEPS_PER_TICK
from gaitopt.robots.own import BACKLASH_FIELD, PAYLOAD_FIELD, SIDES, RobotFile, RobotFileError

CONTROL_RATE_HZ = 83.0
"""The gait engine's rate, as on Jupp."""

JUPP_MASS_KG = 2.3
JUPP_LEG_LENGTH_M = 0.26
JUPP_LEG_SERVO = {
    "stall_torque_nm": 2.0,
    "no_load_speed_radps": 5.2,
    "kp_nm_per_rad": 30.0,
    "armature_kgm2": 0.005,
    "damping_nms": 0.05,
    "frictionloss_nm": 0.02,
}
JUPP_ARM_SERVO = {
    "stall_torque_nm": 0.9,
    "no_load_speed_radps": 5.2,
    "kp_nm_per_rad": 6.0,
    "armature_kgm2": 0.002,
    "damping_nms": 0.03,
    "frictionloss_nm": 0.01,
}
"""Jupp's servos (``gaitopt.robots.jupp``), the default scaled to another robot."""

GYRO = "gaitopt_gyro"
FLOOR = "gaitopt_floor"
ROOT = "gaitopt_root"
PAYLOAD = "gaitopt_payload"
PLAY_SUFFIX = "_gaitopt_play"


@dataclass(frozen=True)
class Leg:
    """One leg as the model has it at the engine's zero pose (m, world frame).

    Attributes:
        thigh_m, shank_m: hip pitch axis to knee axis, knee axis to ankle pitch axis.
        hip_xyz_m: the hip pitch axis's anchor, shape (3,).
        foot_body: the body the sole geom is on.
        sole_geom: the geom that touches the floor.
        sole_length_m, sole_width_m: its extent along x and y.
        sole_tilt_rad: angle between its bottom's normal and the vertical.
    """

    thigh_m: float
    shank_m: float
    hip_xyz_m: tuple[float, float, float]
    foot_body: str
    sole_geom: str
    sole_length_m: float
    sole_width_m: float
    sole_tilt_rad: float

    @property
    def length_m(self) -> float:
        return self.thigh_m + self.shank_m


@dataclass(frozen=True)
class BuiltRobot:
    """A team's model with everything the walk needs (see the module docstring).

    Attributes:
        file: the description it was built from.
        xml: the walkable model's MJCF at ``PHYSICS_STEPS_PER_TICK`` steps per tick.
        actuator_names: the servos in the model's order.
        servo_map: per servo ``(target, sign, offset_rad)`` (``RobotDescription``).
        legs: per side (``left``, ``right``).
        trunk_body, root_body, root_joint, imu_site: names in the model.
        imu_body: the body the gyro's site is on.
        mass_kg: the whole robot.
        added: what gaitopt added to the model, in words.
        leg_servo, arm_servo: the servo numbers used (explicit or scaled, then the
            overrides), the gear play ``backlash_rad`` among them (0: none).
        overrides: the variant's ``(field, value)`` pairs (empty: the file's robot).
    """

    file: RobotFile
    xml: str
    actuator_names: tuple[str, ...]
    servo_map: tuple[tuple[int, float, float], ...]
    legs: dict[str, Leg]
    trunk_body: str
    root_body: str
    root_joint: str
    imu_site: str
    imu_body: str
    mass_kg: float
    added: tuple[str, ...]
    leg_servo: dict[str, float]
    arm_servo: dict[str, float]
    overrides: tuple[tuple[str, float], ...] = ()

    @property
    def leg_length_m(self) -> float:
        return 0.5 * (self.legs["left"].length_m + self.legs["right"].length_m)

    @property
    def hip_half_width_m(self) -> float:
        return 0.5 * abs(self.legs["left"].hip_xyz_m[1] - self.legs["right"].hip_xyz_m[1])


def _fail(robot: RobotFile, message: str) -> RobotFileError:
    return RobotFileError(f"{robot.path}: {message}")


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _compile(mujoco, spec, robot: RobotFile, what: str):  # type: ignore[no-untyped-def]
    try:
        return spec.compile()
    except Exception as exc:  # MuJoCo raises ValueError, or its own errors
        raise _fail(robot, f"{what} does not compile: {_first_line(exc)}") from None


def _servo_numbers(
    robot: RobotFile, mass_kg: float, leg_m: float, overrides: dict[str, float]
) -> tuple[dict, dict]:
    """The leg and arm servos: the file's numbers, the rest Jupp's scaled, then the
    variant's ``overrides`` (``leg_servo.FIELD``); no gear play unless they give it.

    Torques, gains, inertias and frictions scale with mass times leg length (the
    gravity torque at the hip); the no-load speed inversely with the time scale.
    ``mass_kg``: the robot without a payload.
    """
    torque = (mass_kg * leg_m) / (JUPP_MASS_KG * JUPP_LEG_LENGTH_M)
    time = math.sqrt(leg_m / JUPP_LEG_LENGTH_M)

    def scaled(
        servo: str, base: dict[str, float], given: tuple[tuple[str, float], ...]
    ) -> dict[str, float]:
        out = {k: v / time if k == "no_load_speed_radps" else v * torque for k, v in base.items()}
        out.update(dict(given))
        out[BACKLASH_FIELD] = 0.0
        prefix = f"{servo}."
        out.update({k[len(prefix) :]: v for k, v in overrides.items() if k.startswith(prefix)})
        return out

    return (
        scaled("leg_servo", JUPP_LEG_SERVO, robot.leg_servo),
        scaled("arm_servo", JUPP_ARM_SERVO, robot.arm_servo),
    )


def _add_payload(mujoco, spec, model, robot: RobotFile, mass_kg: float) -> None:  # type: ignore[no-untyped-def]
    """``mass_kg`` on the trunk: a body welded to it at the trunk's centre of mass, a small
    box that touches nothing (a body of its own: a trunk with an explicit inertial
    would ignore a geom's mass)."""
    trunk = model.body(robot.trunk_body)
    body = spec.body(robot.trunk_body).add_body(name=PAYLOAD, pos=trunk.ipos.tolist())
    geom = body.add_geom(name=PAYLOAD, type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.03, 0.04, 0.01])
    geom.mass = mass_kg
    geom.contype = geom.conaffinity = 0
    geom.rgba = [0.8, 0.5, 0.1, 1]


def _with_play(xml: str, play: dict[str, float], spec) -> tuple[str, int]:  # type: ignore[no-untyped-def]
    """The MJCF ``xml`` with a passive hinge right after each joint of ``play`` (joint
    name -> total play, rad) on the same axis and anchor, limited to +- half the play
    (Jupp's gear play: ``gaitopt.robots.jupp``), and how many it added."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(xml)
    added = 0
    for parent in root.iter():
        if parent.tag not in ("body", "frame"):
            continue
        children = list(parent)
        for i in reversed(range(len(children))):
            child = children[i]
            name = child.get("name", "")
            if child.tag != "joint" or play.get(name, 0.0) <= 0.0:
                continue
            joint, half = spec.joint(name), 0.5 * play[name]
            attributes = {
                "name": f"{name}{PLAY_SUFFIX}",
                "type": "hinge",
                "pos": _f(*joint.pos),
                "axis": _f(*joint.axis),
                "limited": "true",
                "range": _f(-half, half),
                "armature": "0.0002",
                "damping": "0.002",
                "frictionloss": "0",
                "stiffness": "0",
                "ref": "0",
                "springref": "0",
            }
            parent.insert(i + 1, ET.Element("joint", attributes))
            added += 1
    return ET.tostring(root, encoding="unicode"), added


def _f(*values: float) -> str:
    return " ".join(f"{float(v):.9g}" for v in values)


def _name_everything(spec) -> None:  # type: ignore[no-untyped-def]
    """Give unnamed bodies and geoms a name, so that the compiled model and the spec
    can be matched by name (names change nothing in the physics)."""
    for i, body in enumerate(spec.bodies):
        if not body.name:
            body.name = f"gaitopt_body_{i}"
    for i, geom in enumerate(spec.geoms):
        if not geom.name:
            geom.name = f"gaitopt_geom_{i}"


def _root(mujoco, spec, model, robot: RobotFile, added: list[str]) -> tuple[str, str]:  # type: ignore[no-untyped-def]
    """(root body, its free joint's name); adds the free joint if the root has none."""
    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.trunk_body)
    if trunk < 0:
        names = [model.body(i).name for i in range(1, model.nbody)]
        raise _fail(
            robot,
            f"robot.trunk_body: the model has no body {robot.trunk_body!r} ({', '.join(names)})",
        )
    root = trunk
    while model.body_parentid[root] != 0:
        root = int(model.body_parentid[root])
    if root == 0:
        raise _fail(robot, "robot.trunk_body is the world; name the robot's trunk")
    root_name = model.body(root).name
    free = mujoco.mjtJoint.mjJNT_FREE
    joints = [j for j in range(model.njnt) if model.jnt_bodyid[j] == root]
    for j in joints:
        if model.jnt_type[j] == free:
            name = model.joint(j).name
            if not name:
                spec.body(root_name).joints[0].name = ROOT
                name = ROOT
            return root_name, name
    if joints:
        raise _fail(
            robot,
            f"the root body {root_name!r} is held to the world by joint "
            f"{model.joint(joints[0]).name!r}; a walking robot needs a free root",
        )
    spec.body(root_name).add_freejoint(name=ROOT)
    added.append(f"a free joint at the root body {root_name!r}")
    return root_name, ROOT


def _check_joints(mujoco, model, robot: RobotFile) -> None:  # type: ignore[no-untyped-def]
    hinge = mujoco.mjtJoint.mjJNT_HINGE
    kinds = {0: "free", 1: "ball", 2: "slide", 3: "hinge"}
    for j in robot.joints:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j.joint)
        if jid < 0:
            hinges = [model.joint(i).name for i in range(model.njnt) if model.jnt_type[i] == hinge]
            raise _fail(
                robot,
                f"{j.role}: the model has no joint {j.joint!r} (its hinges: {', '.join(hinges)})",
            )
        if model.jnt_type[jid] != hinge:
            kind = kinds.get(int(model.jnt_type[jid]), "other")
            raise _fail(
                robot, f"{j.role}: joint {j.joint!r} is a {kind} joint; a role needs a hinge"
            )


def _engine_zero(mujoco, model, robot: RobotFile):  # type: ignore[no-untyped-def]
    """Data at the engine's zero pose: every role joint at its offset."""
    data = mujoco.MjData(model)
    for j in robot.joints:
        data.qpos[model.joint(j.joint).qposadr[0]] = j.offset_rad
    mujoco.mj_kinematics(model, data)
    return data


def _corners(model, data, geom: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The 8 corners of a geom's bounding box in the world, shape (8, 3)."""
    centre, half = model.geom_aabb[geom][:3], model.geom_aabb[geom][3:]
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    local = centre + signs * half
    return data.geom_xpos[geom] + local @ data.geom_xmat[geom].reshape(3, 3).T


def _subtree(model, body: int) -> list[int]:  # type: ignore[no-untyped-def]
    out = [body]
    for b in range(body + 1, model.nbody):
        if model.body_parentid[b] in out:
            out.append(b)
    return out


def _leg(mujoco, model, data, robot: RobotFile, side: str) -> Leg:  # type: ignore[no-untyped-def]
    def joint(role: str) -> int:
        j = robot.role(f"{role}_{side}")
        assert j is not None
        return model.joint(j.joint).id

    hip = data.xanchor[joint("hip_pitch")].copy()
    knee = data.xanchor[joint("knee")].copy()
    ankle = data.xanchor[joint("ankle_pitch")].copy()
    ankle_bodies = [int(model.jnt_bodyid[joint(r)]) for r in ("ankle_pitch", "ankle_roll")]
    foot = max(ankle_bodies)  # the deeper of the two (a child has the higher id)
    declared = dict(robot.feet) if robot.feet else None
    if declared:
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, declared[side])
        if gid < 0:
            raise _fail(robot, f"feet.{side}: the model has no geom {declared[side]!r}")
    else:
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in _subtree(model, foot)]
        if not geoms:
            raise _fail(
                robot, f"the {side} foot (body {model.body(foot).name!r}) has no geom to stand on"
            )
        gid = min(geoms, key=lambda g: float(_corners(model, data, g)[:, 2].min()))
    c = _corners(model, data, gid)
    bottom_normal = data.geom_xmat[gid].reshape(3, 3)[:, 2]
    return Leg(
        thigh_m=float(np.linalg.norm(hip - knee)),
        shank_m=float(np.linalg.norm(knee - ankle)),
        hip_xyz_m=tuple(float(v) for v in hip),  # type: ignore[arg-type]
        foot_body=model.body(int(model.geom_bodyid[gid])).name,
        sole_geom=model.geom(gid).name,
        sole_length_m=float(np.ptp(c[:, 0])),
        sole_width_m=float(np.ptp(c[:, 1])),
        sole_tilt_rad=float(math.acos(min(1.0, abs(bottom_normal[2])))),
    )


def _to_body(mujoco, data, body: int, world_xyz: np.ndarray) -> tuple[list[float], list[float]]:  # type: ignore[no-untyped-def]
    """(position, quaternion) in ``body``'s frame of a world-aligned frame at ``world_xyz``."""
    rot = data.xmat[body].reshape(3, 3)
    pos = rot.T @ (world_xyz - data.xpos[body])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rot).ravel())  # body -> world
    inverse = np.array([quat[0], -quat[1], -quat[2], -quat[3]])
    return pos.tolist(), inverse.tolist()


def _add_sole_sensing(mujoco, spec, model, data, leg: Leg, side: str) -> None:  # type: ignore[no-untyped-def]
    """Two heel force sensors at the sole's heel corners and the sole's centre site."""
    gid = model.geom(leg.sole_geom).id
    c = _corners(model, data, gid)
    bottom = float(c[:, 2].min())
    heel, toe = float(c[:, 0].min()), float(c[:, 0].max())
    right_y, left_y = float(c[:, 1].min()), float(c[:, 1].max())
    half = 0.1 * leg.sole_length_m
    inset = 0.05 * leg.sole_length_m
    body = model.body(leg.foot_body).id
    spec_body = spec.body(leg.foot_body)
    inner_y, outer_y = (right_y + inset, left_y - inset)
    if side == "right":
        inner_y, outer_y = outer_y, inner_y
    for which, y in (("inner", inner_y), ("outer", outer_y)):
        name = f"gaitopt_fsr_{side}_{which}"
        pos, quat = _to_body(mujoco, data, body, np.array([heel + inset, y, bottom + 0.002]))
        site = spec_body.add_site(name=name, pos=pos, quat=quat)
        site.type = mujoco.mjtGeom.mjGEOM_BOX
        site.size = [half, half, max(0.006, 0.05 * leg.sole_length_m)]
        site.group = 3
        sensor = spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_TOUCH, objname=name)
        sensor.objtype = mujoco.mjtObj.mjOBJ_SITE
    centre = np.array([0.5 * (heel + toe), 0.5 * (left_y + right_y), bottom])
    pos, quat = _to_body(mujoco, data, body, centre)
    site = spec_body.add_site(name=f"gaitopt_sole_{side}", pos=pos, quat=quat)
    site.group = 3


def fsr_names(side: str) -> tuple[str, str]:
    """The heel force sensors gaitopt adds under one sole (inner, outer)."""
    return (f"gaitopt_fsr_{side}_inner", f"gaitopt_fsr_{side}_outer")


def sole_site(side: str) -> str:
    return f"gaitopt_sole_{side}"


def _imu(mujoco, spec, model, robot: RobotFile, added: list[str]) -> tuple[str, str]:  # type: ignore[no-untyped-def]
    """(the gyro's site, its body)."""
    site_id = mujoco.mjtObj.mjOBJ_SITE
    if robot.imu_site is not None:
        sid = mujoco.mj_name2id(model, site_id, robot.imu_site)
        if sid < 0:
            raise _fail(robot, f"robot.imu_site: the model has no site {robot.imu_site!r}")
        return robot.imu_site, model.body(int(model.site_bodyid[sid])).name
    sid = mujoco.mj_name2id(model, site_id, "imu")
    if sid >= 0:
        return "imu", model.body(int(model.site_bodyid[sid])).name
    spec.body(robot.trunk_body).add_site(name="gaitopt_imu", pos=[0, 0, 0])
    added.append(f"the gyro's site at the trunk body {robot.trunk_body!r}'s origin")
    return "gaitopt_imu", robot.trunk_body


def _floor(mujoco, spec, model, added: list[str]) -> None:  # type: ignore[no-untyped-def]
    plane = mujoco.mjtGeom.mjGEOM_PLANE
    for g in range(model.ngeom):
        if model.geom_type[g] == plane and model.geom_bodyid[g] == 0:
            spec.geom(model.geom(g).name).name = FLOOR
            return
    geom = spec.worldbody.add_geom(name=FLOOR, type=plane, size=[20, 20, 0.1])
    geom.friction = [0.8, 0.02, 0.002]
    geom.contype = geom.conaffinity = 1  # touches any geom that collides at all
    geom.rgba = [0.3, 0.5, 0.3, 1]
    light = spec.worldbody.add_light(pos=[0, 0, 3], dir=[0, 0, -1])
    light.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    added.append("a floor plane and a light")


def _add_servo(mujoco, spec, model, name: str, joint: str, servo: dict[str, float]) -> None:  # type: ignore[no-untyped-def]
    jid = model.joint(joint).id
    lo, hi = model.jnt_range[jid] if model.jnt_limited[jid] else (-math.pi, math.pi)
    stall = servo["stall_torque_nm"]
    act = spec.add_actuator(name=name, target=joint)
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    act.set_to_position(kp=servo["kp_nm_per_rad"], kv=stall / servo["no_load_speed_radps"])
    act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.forcerange = [-stall, stall]
    act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.ctrlrange = [float(lo), float(hi)]
    spec_joint = spec.joint(joint)
    if model.dof_armature[model.jnt_dofadr[jid]] == 0:
        spec_joint.armature = servo["armature_kgm2"]
    if model.dof_damping[model.jnt_dofadr[jid]] == 0:
        spec_joint.damping = [servo["damping_nms"], 0.0, 0.0]
    if model.dof_frictionloss[model.jnt_dofadr[jid]] == 0:
        spec_joint.frictionloss = servo["frictionloss_nm"]


def _is_arm(role: str) -> bool:
    return role.split("_")[0] in ("shoulder", "elbow")


def _set_options(mujoco, spec, steps_per_tick: int) -> None:  # type: ignore[no-untyped-def]
    o = spec.option
    o.timestep = float(f"{1.0 / CONTROL_RATE_HZ / steps_per_tick:.9g}")
    o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    o.solver = mujoco.mjtSolver.mjSOL_NEWTON
    o.iterations = 30
    o.ls_iterations = 20
    o.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL


def build(robot: RobotFile, overrides: tuple[tuple[str, float], ...] = ()) -> BuiltRobot:
    """The walkable model of ``robot``, or of its variant ``overrides`` (checked
    ``(field, value)`` pairs of :data:`gaitopt.robots.own.OVERRIDE_FIELDS`; see the
    module docstring).

    Raises:
        RobotFileError: a model that does not compile, a joint it lacks or of the
            wrong type, a trunk it lacks, a root held to the world, a declared site or
            geom it lacks; one line.
    """
    import mujoco

    changes = dict(overrides)

    try:
        spec = mujoco.MjSpec.from_file(str(robot.model_path))
    except Exception as exc:
        raise _fail(
            robot, f"model {robot.model_path.name} does not compile: {_first_line(exc)}"
        ) from None
    model_dir = robot.model_path.parent
    spec.meshdir = str(model_dir / spec.meshdir) if spec.meshdir else str(model_dir)
    spec.texturedir = str(model_dir / spec.texturedir) if spec.texturedir else str(model_dir)
    model = _compile(mujoco, spec, robot, f"model {robot.model_path.name}")
    _check_joints(mujoco, model, robot)
    added: list[str] = []
    _name_everything(spec)
    root_body, root_joint = _root(mujoco, spec, model, robot, added)
    for act in list(spec.actuators):
        spec.delete(act)
    if model.nu:
        added.append(f"servos replacing the model's {model.nu} actuators")
    _floor(mujoco, spec, model, added)
    imu_site, imu_body = _imu(mujoco, spec, model, robot, added)
    spec.add_sensor(
        name=GYRO,
        type=mujoco.mjtSensor.mjSENS_GYRO,
        objname=imu_site,
        objtype=mujoco.mjtObj.mjOBJ_SITE,
        cutoff=robot.gyro_range_radps,
    )
    _set_options(mujoco, spec, PHYSICS_STEPS_PER_TICK)
    model = _compile(mujoco, spec, robot, "the model with its floor and gyro")
    own_mass = float(np.sum(model.body_mass))
    payload = changes.get(PAYLOAD_FIELD, 0.0)
    if payload > 0.0:
        _add_payload(mujoco, spec, model, robot, payload)
        added.append(f"a payload of {payload:g} kg on the trunk")
        model = _compile(mujoco, spec, robot, "the model with its payload")
    data = _engine_zero(mujoco, model, robot)
    legs = {side: _leg(mujoco, model, data, robot, side) for side in SIDES}
    if legs["left"].sole_geom == legs["right"].sole_geom:
        raise _fail(robot, f"both feet stand on the geom {legs['left'].sole_geom!r}")
    for side in SIDES:
        _add_sole_sensing(mujoco, spec, model, data, legs[side], side)
    added.append("two heel force sensors and a centre site under each sole")
    mass = float(np.sum(model.body_mass))
    leg_m = 0.5 * (legs["left"].length_m + legs["right"].length_m)
    if leg_m <= 0.01:
        raise _fail(
            robot,
            f"the legs are {leg_m * 1000:.1f} mm long: the hip, knee and ankle joints sit together",
        )
    leg_servo, arm_servo = _servo_numbers(robot, own_mass, leg_m, changes)
    names, servo_map = [], []
    for j in robot.joints:
        name = f"gaitopt_{j.role}"
        _add_servo(mujoco, spec, model, name, j.joint, arm_servo if _is_arm(j.role) else leg_servo)
        names.append(name)
        servo_map.append((j.target_index, j.sign, j.offset_rad))
    assigned = {j.joint for j in robot.joints}
    held = []
    for jid in range(model.njnt):
        joint = model.joint(jid)
        if joint.name in assigned or model.jnt_type[jid] in (0, 1):  # free, ball
            continue
        if not joint.name:
            continue  # an unnamed joint cannot be addressed; it stays passive
        name = f"gaitopt_hold_{joint.name}"
        _add_servo(mujoco, spec, model, name, joint.name, leg_servo)
        names.append(name)
        servo_map.append((-1, 1.0, 0.0))
        held.append(joint.name)
    if held:
        added.append(f"servos holding the joints without a role at zero ({', '.join(held)})")
    added.append(f"{len(robot.joints)} position servos on the joints with a role")
    _compile(mujoco, spec, robot, "the walkable model")
    xml = spec.to_xml()
    play = {
        j.joint: (arm_servo if _is_arm(j.role) else leg_servo)[BACKLASH_FIELD] for j in robot.joints
    }
    wanted = sum(v > 0.0 for v in play.values())
    if wanted:
        xml, placed = _with_play(xml, play, spec)
        if placed != wanted:
            raise _fail(robot, f"gear play: {wanted - placed} joints with a role not found")
        added.append("gear play: a passive hinge after each joint with a role")
        try:
            mujoco.MjModel.from_xml_string(xml)
        except Exception as exc:
            why = _first_line(exc)
            raise _fail(robot, f"the model with gear play does not compile: {why}") from None
    return BuiltRobot(
        file=robot,
        xml=xml,
        actuator_names=tuple(names),
        servo_map=tuple(servo_map),
        legs=legs,
        trunk_body=robot.trunk_body,
        root_body=root_body,
        root_joint=root_joint,
        imu_site=imu_site,
        imu_body=imu_body,
        mass_kg=mass,
        added=tuple(added),
        leg_servo=leg_servo,
        arm_servo=arm_servo,
        overrides=tuple(overrides),
    )


_XML: dict[tuple[str, tuple[tuple[str, float], ...], int], str] = {}


def xml_for(built: BuiltRobot, steps_per_tick: int) -> str:
    """The walkable model's MJCF with the timestep of ``steps_per_tick`` steps per tick."""
    if steps_per_tick == PHYSICS_STEPS_PER_TICK:
        return built.xml
    key = (built.file.digest, built.overrides, steps_per_tick)
    text = _XML.get(key)
    if text is None:
        import mujoco

        spec = mujoco.MjSpec.from_string(built.xml)
        _set_options(mujoco, spec, steps_per_tick)
        text = _XML[key] = spec.to_xml()
    return text
