"""The simulated robot: a Jupp-like kid-size humanoid, its dimensions, masses and servos.

Every number of the robot lives in this module, in :class:`JuppSpec`; ``build_mjcf``
turns a spec into MJCF text. ``robots/jupp.xml`` is the rendered default (regenerate it
with ``python -m gaitopt.robots.jupp > src/gaitopt/robots/jupp.xml``; a test checks that it
is current). ``docs/robot.md`` explains where the numbers come from.

Frames: x forward, y left, z up; the sole of each foot at z = 0 when standing. All
pitch joints turn about +y, all roll joints about +x, all yaw joints about +z, so a
positive hip pitch swings the leg *backwards* and a positive knee angle bends it. The
gait's kinematic interface (:mod:`gaitopt.gait.kinematics`) hides these signs.
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass

from gaitopt.physics import PHYSICS_STEPS_PER_TICK
from gaitopt.robots.description import RobotDescription

CONTROL_RATE_HZ = 83.0
"""Joint targets are updated at Jupp's Pocket PC rate (Sec. III)."""

SIDES = ("left", "right")
LEG_SIGN = {"left": -1, "right": 1}
"""The paper's Lambda: -1 for the left leg, +1 for the right leg (Sec. IV)."""

LEG_JOINTS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
ARM_JOINTS = ("shoulder_pitch", "shoulder_roll", "elbow")
TRUNK_JOINT = "trunk_pitch"
JOINT_AXES = {
    "hip_yaw": "0 0 1",
    "hip_roll": "1 0 0",
    "hip_pitch": "0 1 0",
    "knee": "0 1 0",
    "ankle_pitch": "0 1 0",
    "ankle_roll": "1 0 0",
    "shoulder_pitch": "0 1 0",
    "shoulder_roll": "1 0 0",
    "elbow": "0 1 0",
    "trunk_pitch": "0 1 0",
}


def joint_name(joint: str, side: str | None = None) -> str:
    """MJCF name of a joint: ``knee_left``, ``trunk_pitch``."""
    return joint if side is None else f"{joint}_{side}"


def actuated_joint_names() -> tuple[str, ...]:
    """The 19 servo joints in actuator order: legs (left, right), trunk, arms (left, right)."""
    legs = tuple(joint_name(j, s) for s in SIDES for j in LEG_JOINTS)
    arms = tuple(joint_name(j, s) for s in SIDES for j in ARM_JOINTS)
    return (*legs, TRUNK_JOINT, *arms)


def fsr_names(side: str) -> tuple[str, str]:
    """The two heel force sensing resistors of one foot (inner, outer)."""
    return (f"fsr_{side}_inner", f"fsr_{side}_outer")


GYRO_SENSOR = "trunk_gyro"
TRUNK_BODY = "torso"
PELVIS_BODY = "pelvis"
IMU_SITE = "imu"


@dataclass(frozen=True)
class ServoSpec:
    """A hobby RC servo driven as a position servo.

    The torque follows the DC motor's line: stall torque at zero speed, zero torque at
    the no-load speed. With a proportional controller saturating at the stall torque
    that is a position actuator with ``kv = stall / no_load_speed`` and a force range
    of +-stall; the speed limit is physical, not a clamp on the target.

    Attributes:
        stall_torque_nm: torque limit (N m).
        no_load_speed_radps: speed at zero load (rad/s).
        kp_nm_per_rad: proportional gain of the servo's position loop (N m / rad).
        armature_kgm2: rotor inertia reflected through the gearbox (kg m^2).
        damping_nms: gearbox viscous friction (N m s / rad).
        frictionloss_nm: gearbox dry friction (N m).
        backlash_rad: total free play of the output (rad); 0 disables it.
    """

    stall_torque_nm: float
    no_load_speed_radps: float
    kp_nm_per_rad: float
    armature_kgm2: float
    damping_nms: float
    frictionloss_nm: float
    backlash_rad: float

    @property
    def kv_nms(self) -> float:
        return self.stall_torque_nm / self.no_load_speed_radps


LEG_SERVO = ServoSpec(
    stall_torque_nm=2.0,  # 20 kg cm digital RC servo class (e.g. Futaba S9152)
    no_load_speed_radps=5.2,  # 0.20 s / 60 deg
    kp_nm_per_rad=30.0,  # digital servo: full torque at about 3.8 deg of error
    armature_kgm2=0.005,
    damping_nms=0.05,
    frictionloss_nm=0.02,
    backlash_rad=0.0175,  # about 1 deg of play, as the worn gears of Jupp
)
ARM_SERVO = ServoSpec(
    stall_torque_nm=0.9,  # 9 kg cm standard servo
    no_load_speed_radps=5.2,
    kp_nm_per_rad=6.0,
    armature_kgm2=0.002,
    damping_nms=0.03,
    frictionloss_nm=0.01,
    backlash_rad=0.0,  # the arms' play does not matter for walking; not modelled
)


@dataclass(frozen=True)
class JuppSpec:
    """Dimensions (m) and masses (kg) of the simulated Jupp.

    Jupp (Sec. III): 0.60 m, 2.3 kg, 19 DOF, rectangular aluminium tubes, carbon
    arms and feet, a Pocket PC in the upper trunk. Masses are split as for a servo
    robot: about 55 g per servo, tubes, brackets, battery and computer.
    """

    # legs (thigh and shank of equal length, as the kinematic interface assumes)
    thigh_length_m: float = 0.13
    shank_length_m: float = 0.13
    ankle_height_m: float = 0.035  # ankle axes above the sole
    hip_offset_y_m: float = 0.045  # half the distance between the hip joints
    foot_length_m: float = 0.125
    foot_width_m: float = 0.068
    foot_thickness_m: float = 0.008
    foot_forward_offset_m: float = 0.012  # sole centre ahead of the ankle axis
    # trunk
    pelvis_height_m: float = 0.04
    trunk_joint_height_m: float = 0.025  # trunk pitch axis above the hip axes
    torso_length_m: float = 0.21
    torso_depth_m: float = 0.075
    torso_width_m: float = 0.13
    pocket_pc_height_m: float = 0.16  # its centre above the trunk joint
    head_radius_m: float = 0.035
    shoulder_height_m: float = 0.18  # above the trunk joint
    shoulder_offset_y_m: float = 0.085
    upper_arm_length_m: float = 0.10
    forearm_length_m: float = 0.10
    # masses (kg)
    pelvis_mass_kg: float = 0.20  # pelvis plate, 2 hip yaw servos
    hip_yaw_link_mass_kg: float = 0.05
    hip_roll_link_mass_kg: float = 0.07  # hip roll and pitch servos' bracket
    thigh_mass_kg: float = 0.14  # tube, knee servo
    shank_mass_kg: float = 0.16  # tube, ankle pitch servo
    ankle_link_mass_kg: float = 0.04
    foot_mass_kg: float = 0.08  # carbon sole, ankle roll servo horn, FSRs
    torso_mass_kg: float = 0.40  # tubes, battery, trunk and shoulder servos
    pocket_pc_mass_kg: float = 0.20
    head_mass_kg: float = 0.05
    upper_arm_mass_kg: float = 0.09
    forearm_mass_kg: float = 0.08
    trunk_payload_kg: float = 0.0  # extra mass at the Pocket PC's place (a variant's)
    # floor
    floor_friction: float = 0.8  # carpet on rubber-free carbon soles
    leg_servo: ServoSpec = LEG_SERVO
    arm_servo: ServoSpec = ARM_SERVO
    # sensors
    gyro_range_radps: float = 5.236  # ADXRS300: +-300 deg/s (the wider of Jupp's two)

    @property
    def leg_length_m(self) -> float:
        """Hip axes to ankle axes, leg straight."""
        return self.thigh_length_m + self.shank_length_m

    @property
    def hip_height_m(self) -> float:
        return self.leg_length_m + self.ankle_height_m

    @property
    def total_mass_kg(self) -> float:
        leg = (
            self.hip_yaw_link_mass_kg
            + self.hip_roll_link_mass_kg
            + self.thigh_mass_kg
            + self.shank_mass_kg
            + self.ankle_link_mass_kg
            + self.foot_mass_kg
        )
        arm = self.upper_arm_mass_kg + self.forearm_mass_kg
        trunk = (
            self.pelvis_mass_kg
            + self.torso_mass_kg
            + self.pocket_pc_mass_kg
            + self.trunk_payload_kg
        )
        return 2 * leg + 2 * arm + trunk + self.head_mass_kg

    @property
    def height_m(self) -> float:
        top_of_head = self.trunk_joint_height_m + self.torso_length_m + 2 * self.head_radius_m
        return self.hip_height_m + top_of_head


def physics_timestep_s(steps_per_tick: int = PHYSICS_STEPS_PER_TICK) -> float:
    """The physics timestep (s) of ``steps_per_tick`` steps per 83 Hz control tick.

    An integer number of steps per tick keeps the control period exactly Jupp's
    (4.016 ms for 3 steps, 2.008 ms for 6). The value is rounded to the 9 significant
    digits the MJCF carries, so that a model compiled with one timestep and a model
    switched to it at run time (:meth:`gaitopt.sim.robot.SimRobot.set_steps_per_tick`)
    step identically.
    """
    return float(f"{1.0 / CONTROL_RATE_HZ / steps_per_tick:.9g}")


def _f(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _servo_joint(name: str, servo: ServoSpec, lo: float, hi: float) -> str:
    """The actuated hinge, plus a passive hinge on the same axis for the backlash."""
    axis = JOINT_AXES[name.rsplit("_", 1)[0]] if name != TRUNK_JOINT else JOINT_AXES[name]
    text = (
        f'<joint name="{name}" axis="{axis}" range="{_f(lo, hi)}" '
        f'armature="{servo.armature_kgm2:g}" damping="{servo.damping_nms:g}" '
        f'frictionloss="{servo.frictionloss_nm:g}"/>'
    )
    if servo.backlash_rad > 0.0:
        half = servo.backlash_rad / 2
        text += (
            f'<joint name="{name}_play" axis="{axis}" range="{_f(-half, half)}" '
            f'armature="0.0002" damping="0.002"/>'
        )
    return text


def _leg(spec: JuppSpec, side: str) -> str:
    y = spec.hip_offset_y_m * (1 if side == "left" else -1)
    s = spec.leg_servo
    # FSRs sit under the heel's corners, where a box sole touches the floor
    inner_y = -(0.5 * spec.foot_width_m - 0.006) * (1 if side == "left" else -1)
    outer_y = -inner_y
    heel_x = spec.foot_forward_offset_m - 0.5 * spec.foot_length_m + 0.006
    sole_z = -spec.ankle_height_m
    foot_z = sole_z + spec.foot_thickness_m / 2
    hx, hy, hz = spec.foot_length_m / 2, spec.foot_width_m / 2, spec.foot_thickness_m / 2
    fsr_z = sole_z + 0.002
    j = {n: f"{n}_{side}" for n in (*LEG_JOINTS,)}
    return f"""
      <body name="hip_yaw_link_{side}" pos="{_f(0, y, 0)}">
        {_servo_joint(j["hip_yaw"], s, -0.8, 0.8)}
        <geom class="link" type="box" size="0.02 0.02 0.015" pos="0 0 0.01"
              mass="{spec.hip_yaw_link_mass_kg:g}"/>
        <body name="hip_roll_link_{side}">
          {_servo_joint(j["hip_roll"], s, -0.6, 0.6)}
          <geom class="link" type="box" size="0.025 0.02 0.02" mass="{spec.hip_roll_link_mass_kg:g}"/>
          <body name="thigh_{side}">
            {_servo_joint(j["hip_pitch"], s, -1.8, 1.2)}
            <geom class="tube" type="box" size="0.018 0.022 {spec.thigh_length_m / 2:g}"
                  pos="{_f(0, 0, -spec.thigh_length_m / 2)}" mass="{spec.thigh_mass_kg:g}"/>
            <body name="shank_{side}" pos="{_f(0, 0, -spec.thigh_length_m)}">
              {_servo_joint(j["knee"], s, -0.05, 2.6)}
              <geom class="tube" type="box" size="0.018 0.022 {spec.shank_length_m / 2:g}"
                    pos="{_f(0, 0, -spec.shank_length_m / 2)}" mass="{spec.shank_mass_kg:g}"/>
              <body name="ankle_link_{side}" pos="{_f(0, 0, -spec.shank_length_m)}">
                {_servo_joint(j["ankle_pitch"], s, -1.2, 1.2)}
                <geom class="link" type="box" size="0.015 0.015 0.012"
                      mass="{spec.ankle_link_mass_kg:g}"/>
                <body name="foot_{side}">
                  {_servo_joint(j["ankle_roll"], s, -0.6, 0.6)}
                  <geom name="sole_{side}" class="sole" type="box" size="{_f(hx, hy, hz)}"
                        pos="{_f(spec.foot_forward_offset_m, 0, foot_z)}"
                        mass="{spec.foot_mass_kg:g}"/>
                  <site name="fsr_{side}_inner" type="box" size="0.012 0.012 0.006"
                        pos="{_f(heel_x, inner_y, fsr_z)}"/>
                  <site name="fsr_{side}_outer" type="box" size="0.012 0.012 0.006"
                        pos="{_f(heel_x, outer_y, fsr_z)}"/>
                  <site name="sole_centre_{side}" pos="{_f(spec.foot_forward_offset_m, 0, sole_z)}"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>"""


def _arm(spec: JuppSpec, side: str) -> str:
    y = spec.shoulder_offset_y_m * (1 if side == "left" else -1)
    a = spec.arm_servo
    roll_lo, roll_hi = (-0.2, 1.5) if side == "left" else (-1.5, 0.2)
    return f"""
        <body name="upper_arm_{side}" pos="{_f(0, y, spec.shoulder_height_m)}">
          {_servo_joint(f"shoulder_pitch_{side}", a, -2.5, 2.5)}
          {_servo_joint(f"shoulder_roll_{side}", a, roll_lo, roll_hi)}
          <geom class="carbon" type="capsule" size="0.012"
                fromto="{_f(0, 0, 0, 0, 0, -spec.upper_arm_length_m)}"
                mass="{spec.upper_arm_mass_kg:g}"/>
          <body name="forearm_{side}" pos="{_f(0, 0, -spec.upper_arm_length_m)}">
            {_servo_joint(f"elbow_{side}", a, -2.2, 0.1)}
            <geom class="carbon" type="capsule" size="0.01"
                  fromto="{_f(0, 0, 0, 0, 0, -spec.forearm_length_m)}"
                  mass="{spec.forearm_mass_kg:g}"/>
          </body>
        </body>"""


def _payload(spec: JuppSpec) -> str:
    """A payload on the trunk at the Pocket PC's place (nothing when it is 0 kg).

    It collides with nothing, so it changes the masses only; with 0 kg the MJCF is
    that of the robot without one, character for character.
    """
    if spec.trunk_payload_kg == 0.0:
        return ""
    return (
        f'<geom name="payload" type="box" size="0.03 0.04 0.01" rgba="0.8 0.5 0.1 1" '
        f'contype="0" conaffinity="0" pos="{_f(-0.01, 0, spec.pocket_pc_height_m + 0.025)}" '
        f'mass="{spec.trunk_payload_kg:g}"/>\n        '
    )


def build_mjcf(spec: JuppSpec = JuppSpec(), steps_per_tick: int = PHYSICS_STEPS_PER_TICK) -> str:
    """MJCF text of the robot on a flat carpet, with its 19 servos and sensors.

    The floor is a plane; :mod:`gaitopt.sim.disturbances` tilts it, softens it and
    changes its friction per trial. The timestep is that of ``steps_per_tick``
    physics steps per control tick (a trial may switch it: ``TrialDefinition``).
    """
    leg, arm = spec.leg_servo, spec.arm_servo
    actuators = []
    for name in actuated_joint_names():
        servo = arm if name.split("_")[0] in ("shoulder", "elbow") else leg
        actuators.append(
            f'<position name="{name}" joint="{name}" kp="{servo.kp_nm_per_rad:g}" '
            f'kv="{servo.kv_nms:.4g}" forcerange="{_f(-servo.stall_torque_nm, servo.stall_torque_nm)}" '
            f'ctrlrange="-3 3"/>'
        )
    pelvis_z = spec.hip_height_m
    torso_half = spec.torso_length_m / 2
    return f"""<mujoco model="jupp">
  <!-- Generated by gaitopt.robots.jupp.build_mjcf: edit JuppSpec, not this file. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{physics_timestep_s(steps_per_tick):.9g}" integrator="implicitfast" solver="Newton"
          iterations="30" ls_iterations="20" cone="pyramidal">
    <flag island="disable"/>
  </option>
  <size memory="4M"/>
  <visual><global offwidth="1280" offheight="720"/></visual>
  <default>
    <geom contype="1" conaffinity="0" condim="3" rgba="0.7 0.7 0.75 1"/>
    <default class="link"><geom rgba="0.2 0.2 0.25 1"/></default>
    <default class="tube"><geom rgba="0.75 0.75 0.8 1"/></default>
    <default class="carbon"><geom rgba="0.15 0.15 0.15 1"/></default>
    <default class="sole"><geom rgba="0.1 0.1 0.1 1" friction="{spec.floor_friction:g} 0.02 0.002"/></default>
    <site group="3" rgba="1 0.3 0.3 0.5"/>
  </default>
  <asset>
    <texture name="carpet" type="2d" builtin="checker" rgb1="0.25 0.45 0.25" rgb2="0.3 0.5 0.3"
             width="256" height="256"/>
    <material name="carpet" texture="carpet" texrepeat="8 8"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="20 20 0.1" material="carpet" contype="0" conaffinity="1"
          friction="{spec.floor_friction:g} 0.02 0.002"/>
    <body name="{PELVIS_BODY}" pos="{_f(0, 0, pelvis_z)}">
      <freejoint name="root"/>
      <geom class="link" type="box" size="{_f(0.035, spec.hip_offset_y_m + 0.02, spec.pelvis_height_m / 2)}"
            pos="{_f(0, 0, spec.pelvis_height_m / 2 - 0.01)}" mass="{spec.pelvis_mass_kg:g}"/>
      <body name="{TRUNK_BODY}" pos="{_f(0, 0, spec.trunk_joint_height_m)}">
        {_servo_joint(TRUNK_JOINT, leg, -0.6, 0.6)}
        <geom name="torso" class="tube" type="box"
              size="{_f(spec.torso_depth_m / 2, spec.torso_width_m / 2, torso_half)}"
              pos="{_f(0, 0, torso_half)}" mass="{spec.torso_mass_kg:g}"/>
        <geom name="pocket_pc" class="link" type="box" size="0.04 0.055 0.012"
              pos="{_f(-0.01, 0, spec.pocket_pc_height_m)}" mass="{spec.pocket_pc_mass_kg:g}"/>
        <geom name="head" type="sphere" size="{spec.head_radius_m:g}"
              pos="{_f(0, 0, spec.torso_length_m + spec.head_radius_m)}" mass="{spec.head_mass_kg:g}"/>
        {_payload(spec)}<site name="{IMU_SITE}" pos="{_f(0, 0, 0.10)}"/>
        {_arm(spec, "left")}
        {_arm(spec, "right")}
      </body>
      {_leg(spec, "left")}
      {_leg(spec, "right")}
    </body>
  </worldbody>
  <contact>
    <pair geom1="sole_left" geom2="sole_right"/>
  </contact>
  <actuator>
    {chr(10).join("    " + a for a in actuators).strip()}
  </actuator>
  <sensor>
    <gyro name="{GYRO_SENSOR}" site="{IMU_SITE}" cutoff="{spec.gyro_range_radps:g}"/>
    <touch name="fsr_left_inner" site="fsr_left_inner"/>
    <touch name="fsr_left_outer" site="fsr_left_outer"/>
    <touch name="fsr_right_inner" site="fsr_right_inner"/>
    <touch name="fsr_right_outer" site="fsr_right_outer"/>
  </sensor>
</mujoco>
"""


def spec_table(spec: JuppSpec = JuppSpec()) -> str:
    """Markdown tables of the spec's dimensions, masses and servos (for ``docs/robot.md``)."""
    lines = ["| quantity | value |", "|---|---|"]
    for f in dataclasses.fields(spec):
        value = getattr(spec, f.name)
        if isinstance(value, ServoSpec):
            continue
        lines.append(f"| `{f.name}` | {value:g} |")
    lines.append(f"| total mass (kg) | {spec.total_mass_kg:.3f} |")
    lines.append(f"| height (m) | {spec.height_m:.3f} |")
    lines += ["", "| servo | " + " | ".join(f.name for f in dataclasses.fields(ServoSpec)) + " |"]
    lines.append("|---" * (1 + len(dataclasses.fields(ServoSpec))) + "|")
    for name, servo in (("legs and trunk", spec.leg_servo), ("arms", spec.arm_servo)):
        values = " | ".join(f"{getattr(servo, f.name):g}" for f in dataclasses.fields(servo))
        lines.append(f"| {name} | {values} |")
    return "\n".join(lines) + "\n"


NOT_OVERRIDABLE = {
    "floor_friction": "the floor is the world's: set world.friction_range",
}
"""Spec fields a robot override may not set, and why."""


def overridable_fields() -> dict[str, float]:
    """Every number of the spec an override may set, by name, with its default.

    The servos' numbers are named ``leg_servo.kp_nm_per_rad``, ``arm_servo.backlash_rad``.
    """
    spec = JuppSpec()
    out: dict[str, float] = {}
    for f in dataclasses.fields(spec):
        value = getattr(spec, f.name)
        if isinstance(value, ServoSpec):
            for g in dataclasses.fields(value):
                out[f"{f.name}.{g.name}"] = getattr(value, g.name)
        elif f.name not in NOT_OVERRIDABLE:
            out[f.name] = value
    return out


def spec_with(overrides: tuple[tuple[str, float], ...] = ()) -> JuppSpec:
    """The default spec with ``overrides`` (``(field, value)`` pairs) applied.

    Raises:
        ValueError: an unknown or not overridable field, or a value that makes no
            robot (not finite, a negative mass or length, a servo without torque);
            the message names the field.
    """
    known = overridable_fields()
    spec = JuppSpec()
    servos: dict[str, dict[str, float]] = {}
    top: dict[str, float] = {}
    for name, value in overrides:
        if name in NOT_OVERRIDABLE:
            raise ValueError(f"robot field {name!r} cannot be overridden: {NOT_OVERRIDABLE[name]}")
        if name not in known:
            raise ValueError(f"robot jupp has no field {name!r}; known: {', '.join(sorted(known))}")
        if isinstance(value, bool) or not isinstance(value, int | float) or value != value:
            raise ValueError(f"robot field {name} must be a number, got {value!r}")
        if value in (float("inf"), float("-inf")) or value < 0:
            raise ValueError(f"robot field {name} must be a finite number >= 0, got {value!r}")
        if "." in name:
            servo, field_name = name.split(".", 1)
            servos.setdefault(servo, {})[field_name] = float(value)
        else:
            top[name] = float(value)
    for servo, values in servos.items():
        top_value = dataclasses.replace(getattr(spec, servo), **values)
        for must in ("stall_torque_nm", "no_load_speed_radps", "kp_nm_per_rad"):
            if getattr(top_value, must) <= 0:
                raise ValueError(f"robot field {servo}.{must} must be above 0")
        top[servo] = top_value  # type: ignore[assignment]
    spec = dataclasses.replace(spec, **top)
    positive = [f.name for f in dataclasses.fields(spec) if f.name.endswith("_length_m")]
    for name in positive:
        if getattr(spec, name) <= 0:
            raise ValueError(f"robot field {name} must be above 0")
    return spec


def description(
    spec: JuppSpec = JuppSpec(), key: tuple[tuple[str, float], ...] = ()
) -> RobotDescription:
    """Jupp as the simulation drives it (``key``: the overrides the spec was built from)."""
    return RobotDescription(
        name="jupp",
        mjcf=lambda steps_per_tick: build_mjcf(spec, steps_per_tick),
        actuator_names=actuated_joint_names(),
        gyro_sensor=GYRO_SENSOR,
        fsr_sensors={side: fsr_names(side) for side in SIDES},
        trunk_body=TRUNK_BODY,
        pelvis_body=PELVIS_BODY,
        root_joint="root",
        floor_geom="floor",
        sole_geoms={side: f"sole_{side}" for side in SIDES},
        sole_sites={side: f"sole_centre_{side}" for side in SIDES},
        gyro_range_radps=spec.gyro_range_radps,
        control_rate_hz=CONTROL_RATE_HZ,
        leg_length_m=spec.leg_length_m,
        mass_kg=spec.total_mass_kg,
        key=key,
        hip_half_width_m=spec.hip_offset_y_m,
    )


if __name__ == "__main__":
    sys.stdout.write(spec_table() if "--table" in sys.argv[1:] else build_mjcf())
