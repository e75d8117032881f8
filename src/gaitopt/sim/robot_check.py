"""``gaitopt robot-check``: a team's robot description tried out, with plain words on
what looks wrong.

:func:`check` loads the description, reads the mapping off the model, stands the
robot, steps in place and walks a few steps, and returns a :class:`CheckReport`:
what it understood (:attr:`CheckReport.mapping`), what it measured, and the problems
found, each a sentence naming what to fix. The checks:

- each role joint's axis in the world, times its sign, is the role's axis (yaw +z,
  roll +x, pitch and knee and elbow +y: a positive angle of the gait turns the body
  beyond the joint positively about it); a reversed one is a wrong sign, another
  one a joint in the wrong role;
- the soles flat at the gait's zero pose (else the ankle offsets are wrong), the
  legs of equal length, thigh and shank of equal length (the kinematic interface
  assumes it);
- the gyro's site on the trunk (not on a body that moves against it) and turned as
  the trunk (x forward, y left, z up); the heel sensors loaded while standing;
- standing 2 s in the gait's start pose: no sinking, no tipping, no fall;
- stepping in place 6 s, then walking 1 m: no fall.

:func:`stand_problem` is the standing test alone, for the commands that simulate: a
robot that collapses when standing is bad input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from gaitopt.definition import world
from gaitopt.definition.robot import RobotChoice
from gaitopt.definition.trial import TrialDefinition
from gaitopt.gait.engine import TARGET_ROLES, GaitEngine, Sensors
from gaitopt.params import GaitParams, scaled_defaults
from gaitopt.robots import build_file
from gaitopt.robots.own_model import BuiltRobot
from gaitopt.sim.robot import SimRobot
from gaitopt.sim.trial import run_trial, shared_robot

ROLE_AXES = {"yaw": (0.0, 0.0, 1.0), "roll": (1.0, 0.0, 0.0), "pitch": (0.0, 1.0, 0.0)}
"""Every role turns about one of these (``knee`` and ``elbow`` about pitch's)."""

MOTION = {
    "hip_yaw": "turns the toes to the left",
    "hip_roll": "moves the foot to the left",
    "hip_pitch": "swings the leg backwards",
    "knee": "bends the knee backwards",
    "ankle_pitch": "lowers the toes",
    "ankle_roll": "lifts the sole's left edge",
    "trunk_pitch": "leans the trunk forwards",
    "shoulder_pitch": "swings the arm backwards",
    "shoulder_roll": "lifts the arm to the left",
    "elbow": "bends the forearm backwards",
}
"""What a positive angle of each role does (the gait's conventions)."""

STAND_S = 2.0
STEP_IN_PLACE_S = 6.0
WALK_M = 1.0
SINK_FRACTION = 0.1
"""Standing, the pelvis may drop by at most this fraction of the leg's length."""
TIP_RAD = 0.3
"""Standing, the trunk may tilt by at most this much."""


def role_axis(role: str) -> tuple[float, float, float]:
    """The world axis a positive angle of ``role`` (``knee_left``) turns about."""
    base = role.rsplit("_", 1)[0] if role != "trunk_pitch" else role
    if base.endswith("yaw"):
        return ROLE_AXES["yaw"]
    if base.endswith("roll"):
        return ROLE_AXES["roll"]
    return ROLE_AXES["pitch"]


@dataclass
class CheckReport:
    """What :func:`check` found.

    Attributes:
        mapping: lines saying what it understood (roles, bodies, sensors, sizes).
        measured: lines saying what the trials did.
        problems: sentences, each naming what looks wrong and what to fix.
    """

    mapping: list[str] = field(default_factory=list)
    measured: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    def text(self) -> str:
        lines = ["understood:", *(f"  {m}" for m in self.mapping), "tried:"]
        lines += [f"  {m}" for m in self.measured]
        if self.problems:
            lines.append(f"looks wrong ({len(self.problems)}):")
            lines += [f"  - {p}" for p in self.problems]
        else:
            lines.append("nothing looks wrong")
        return "\n".join(lines)


def _mapping(built: BuiltRobot, params: GaitParams) -> list[str]:
    f = built.file
    out = [f"robot {f.name}: model {f.model_path.name}, {built.mass_kg:.2f} kg"]
    for j in f.joints:
        sign = "+" if j.sign > 0 else "-"
        offset = f", zero at {j.offset_rad:+.3f} rad" if j.offset_rad else ""
        out.append(f"{j.role:<20} joint {j.joint} (sign {sign}{offset})")
    missing = [r for r in TARGET_ROLES if f.role(r) is None]
    if missing:
        out.append(f"not on this robot (their targets unused): {', '.join(missing)}")
    out.append(f"trunk body {built.trunk_body}, root body {built.root_body}")
    out.append(f"gyro at site {built.imu_site} on body {built.imu_body}")
    for side, leg in built.legs.items():
        out.append(
            f"{side} leg: thigh {leg.thigh_m * 1000:.0f} mm, shank {leg.shank_m * 1000:.0f} mm, "
            f"sole geom {leg.sole_geom} on {leg.foot_body} "
            f"({leg.sole_length_m * 1000:.0f} x {leg.sole_width_m * 1000:.0f} mm)"
        )
    out.append(
        f"hips {2 * built.hip_half_width_m * 1000:.0f} mm apart; gait scaled: step frequency "
        f"{params.psi:.2f} Hz, weight shift {params.a_shift:.3f} rad"
    )
    s = built.leg_servo
    out.append(
        f"leg servos: stall {s['stall_torque_nm']:.2f} N m, kp {s['kp_nm_per_rad']:.1f} N m/rad, "
        f"no-load {s['no_load_speed_radps']:.2f} rad/s"
    )
    out += [f"added: {a}" for a in built.added]
    return out


def _static_problems(built: BuiltRobot, robot: SimRobot) -> list[str]:
    """Signs, axes, soles, legs and the gyro, read off the model at the gait's zero."""
    import mujoco

    m = robot.model
    d = mujoco.MjData(m)
    f = built.file
    for j in f.joints:
        d.qpos[m.joint(j.joint).qposadr[0]] = j.offset_rad
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    out = []
    for j in f.joints:
        jid = m.joint(j.joint).id
        axis = d.xaxis[jid] * j.sign
        want = np.array(role_axis(j.role))
        along = float(axis @ want)
        base = j.role.rsplit("_", 1)[0] if j.role != "trunk_pitch" else j.role
        if along < -math.cos(math.radians(30)):
            out.append(
                f"joint {j.joint} ({j.role}): a positive {base} angle of the gait turns it the "
                f"wrong way (it should: {MOTION[base]}); flip its sign "
                f"(sign = {int(-j.sign)})"
            )
        elif along < math.cos(math.radians(30)):
            turned = ", ".join(f"{v:+.2f}" for v in axis)
            out.append(
                f"joint {j.joint} ({j.role}) turns about ({turned}) in the world, not about "
                f"the {base} axis ({', '.join(f'{v:+.0f}' for v in want)}): is it the "
                "right joint for this role?"
            )
    for side, leg in built.legs.items():
        if leg.sole_tilt_rad > math.radians(3):
            out.append(
                f"the {side} sole ({leg.sole_geom}) is tilted "
                f"{math.degrees(leg.sole_tilt_rad):.0f} deg at the gait's zero pose: "
                f"set the {side} ankle joints' offset_rad so that it is flat"
            )
    left, right = built.legs["left"], built.legs["right"]
    if abs(left.length_m - right.length_m) > 0.02 * max(left.length_m, right.length_m):
        out.append(
            f"the legs are of unequal length: left {left.length_m * 1000:.0f} mm, right "
            f"{right.length_m * 1000:.0f} mm (hip pitch to knee to ankle pitch axes)"
        )
    for side, leg in built.legs.items():
        if abs(leg.thigh_m - leg.shank_m) > 0.1 * max(leg.thigh_m, leg.shank_m):
            out.append(
                f"the {side} thigh ({leg.thigh_m * 1000:.0f} mm) and shank "
                f"({leg.shank_m * 1000:.0f} mm) differ by more than 10 %: the gait's leg "
                "interface assumes them equal, so the foot drifts as the knee bends"
            )
    imu = m.body(built.imu_body).id
    trunk = m.body(built.trunk_body).id
    if m.body_weldid[imu] != m.body_weldid[trunk]:
        out.append(
            f"the gyro's site {built.imu_site} is on body {built.imu_body}, which moves "
            f"against the trunk {built.trunk_body}: put the gyro on the trunk (robot.imu_site)"
        )
    site = m.site(built.imu_site).id
    frame = d.site_xmat[site].reshape(3, 3)
    turned = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(frame) - 1.0) / 2.0))))
    if turned > 10.0:
        out.append(
            f"the gyro's site {built.imu_site} is turned {turned:.0f} deg from the trunk's axes "
            "(x forward, y left, z up): its roll and pitch rates would be read about other "
            "axes; turn the site to the trunk's axes"
        )
    return out


def _stand(robot: SimRobot, params: GaitParams, seconds: float) -> dict[str, float]:
    """Hold the gait's start pose for ``seconds``: what the trunk and heels did."""
    engine = GaitEngine(params)
    servo = robot.servo_targets(engine.tick(Sensors(), 0.0))
    robot.reset(servo)
    pelvis = robot.data.xpos[robot.pelvis_id]
    start = float(pelvis[2])
    heel = 0.0
    n = int(round(seconds / robot.control_dt_s))
    lowest, tilt = start, 0.0
    for k in range(n):
        robot.step(servo)
        lowest = min(lowest, float(pelvis[2]))
        tilt = max(tilt, robot.torso_tilt_rad())
        if k >= n // 2:
            _, _, left, right = robot.read()
            heel += (left + right) / (n - n // 2)
        if robot.is_unstable():
            return {"start_m": start, "lowest_m": 0.0, "tilt_rad": math.pi, "heel_n": 0.0}
    z_axis = robot.data.xmat[robot.torso_id].reshape(3, 3)[:, 2]
    return {
        "start_m": start,
        "lowest_m": lowest,
        "tilt_rad": tilt,
        "heel_n": heel,
        "lean_x": float(z_axis[0]),
        "lean_y": float(z_axis[1]),
    }


def _lean_words(stood: dict[str, float]) -> str:
    x, y = stood.get("lean_x", 0.0), stood.get("lean_y", 0.0)
    if abs(x) >= abs(y):
        return "forwards" if x > 0 else "backwards"
    return "to the left" if y > 0 else "to the right"


def _stand_problems(stood: dict[str, float], built: BuiltRobot, weight_n: float) -> list[str]:
    out = []
    drop = stood["start_m"] - stood["lowest_m"]
    if drop > SINK_FRACTION * built.leg_length_m:
        out.append(
            f"it sinks: standing, the pelvis dropped {drop * 1000:.0f} mm in {STAND_S:g} s "
            "(servos too weak for its mass: [servo] stall_torque_nm, kp_nm_per_rad; or a "
            "knee sign that bends the knee the other way)"
        )
    if stood["tilt_rad"] > TIP_RAD:
        out.append(
            f"it tips over {_lean_words(stood)} when standing (trunk tilted "
            f"{math.degrees(stood['tilt_rad']):.0f} deg): the centre of mass is not above "
            "the feet, or a pitch or roll joint's sign is wrong"
        )
    if not out and stood["heel_n"] < 0.05 * weight_n:
        out.append(
            f"the heel sensors read {stood['heel_n']:.1f} N while it stands ({weight_n:.0f} N "
            "of weight): the soles gaitopt found do not touch the floor at the heels; "
            "name the sole geoms in [feet]"
        )
    return out


def stand_problem(choice: RobotChoice) -> str | None:
    """Why the robot of ``choice`` cannot be walked (it collapses or tips over when
    standing), in one line, or None; None too for a robot of the registry."""
    if not choice.file:
        return None
    built = build_file(choice.file, choice.sha256)
    robot = SimRobot(choice.description())
    params = scaled_defaults(robot.description.gait_scale())
    stood = _stand(robot, params, STAND_S)
    problems = _stand_problems(stood, built, 9.81 * built.mass_kg)
    problems = [p for p in problems if not p.startswith("the heel sensors")]
    if not problems:
        return None
    name = built.file.name
    return f"{choice.file}: robot {name} cannot stand: {problems[0]}; see gaitopt robot-check"


def check(path: str) -> CheckReport:
    """Try the robot of the description ``path`` (see the module docstring).

    Raises:
        ValueError: the description or its model is bad input (one line).
    """
    from gaitopt.definition.robot import robot_from_file

    choice = robot_from_file(path)
    built = build_file(choice.file, choice.sha256)
    robot = shared_robot(choice)
    params = scaled_defaults(robot.description.gait_scale())
    report = CheckReport(mapping=_mapping(built, params))
    report.problems += _static_problems(built, robot)
    weight = 9.81 * built.mass_kg
    stood = _stand(robot, params, STAND_S)
    report.measured.append(
        f"standing {STAND_S:g} s: pelvis {stood['start_m'] * 1000:.0f} mm high, dropped "
        f"{(stood['start_m'] - stood['lowest_m']) * 1000:.0f} mm, trunk tilted at most "
        f"{math.degrees(stood['tilt_rad']):.1f} deg, heels {stood['heel_n']:.1f} N of "
        f"{weight:.0f} N"
    )
    standing = _stand_problems(stood, built, weight)
    report.problems += standing
    if any(not p.startswith("the heel sensors") for p in standing):
        report.measured.append("not stepped or walked: it cannot stand")
        return report
    quiet = TrialDefinition(robot=choice, world=world.NONE)
    in_place = run_trial(
        replace(params, a_swing=0.0, a_arms=0.0),
        quiet.replace(d_exp_m=100.0, time_limit_s=STEP_IN_PLACE_S),
        0,
    )
    report.measured.append(
        f"stepping in place {STEP_IN_PLACE_S:g} s: {in_place.reason} after "
        f"{in_place.time_s:.1f} s, drifted {in_place.distance_m * 100:.0f} cm"
    )
    if in_place.reason != "timeout":
        report.problems.append(
            f"it falls stepping in place after {in_place.time_s:.1f} s: the weight shift "
            "does not carry it over each foot (a roll joint's sign, or the hips' width)"
        )
    walk = run_trial(params, quiet.replace(d_exp_m=WALK_M, time_limit_s=20.0), 0)
    report.measured.append(
        f"walking {WALK_M:g} m with the scaled hand-tuned gait: {walk.reason} after "
        f"{walk.distance_m:.2f} m in {walk.time_s:.1f} s"
    )
    if walk.reason == "fell":
        report.problems.append(f"it falls walking, after {walk.distance_m:.2f} m")
    elif walk.reason != "reached":
        report.problems.append(
            f"it does not get {WALK_M:g} m in 20 s ({walk.distance_m:.2f} m): it walks on "
            "the spot or in a circle (a pitch joint's sign, or the heel sensing)"
        )
    return report
