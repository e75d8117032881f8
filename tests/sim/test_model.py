"""The MJCF model: Jupp's numbers, named access, servo and sensor definitions."""

from importlib import resources

import mujoco
import numpy as np
import pytest

from gaitopt import physics
from gaitopt.gait.kinematics import leg_to_joints
from gaitopt.robots import jupp
from gaitopt.sim.robot import SimRobot


@pytest.fixture(scope="module")
def robot():
    return SimRobot()


def test_jupp_dimensions_and_mass(robot):
    spec = jupp.JuppSpec()
    assert spec.height_m == pytest.approx(0.60, abs=0.02)
    assert robot.mass_kg == pytest.approx(2.3, abs=0.05)
    assert robot.mass_kg == pytest.approx(spec.total_mass_kg)
    assert robot.model.nu == 19


def test_nineteen_named_servo_joints(robot):
    names = jupp.actuated_joint_names()
    assert len(names) == len(set(names)) == 19
    for name in names:
        assert robot.model.joint(name).type == mujoco.mjtJoint.mjJNT_HINGE
        assert robot.model.actuator(name).trnid[0] == robot.model.joint(name).id


def test_leg_servos_have_backlash_of_about_a_degree(robot):
    for side in jupp.SIDES:
        for joint in jupp.LEG_JOINTS:
            lo, hi = robot.model.joint(f"{joint}_{side}_play").range
            assert hi - lo == pytest.approx(np.radians(1.0), rel=0.05)


def test_servo_torque_speed_line():
    servo = jupp.LEG_SERVO
    # a position actuator with kv = stall/no-load-speed gives zero torque at no-load speed
    assert servo.kv_nms * servo.no_load_speed_radps == pytest.approx(servo.stall_torque_nm)


def test_control_rate_and_timestep(robot):
    assert robot.control_dt_s == pytest.approx(1 / 83.0)
    assert robot.model.opt.timestep == pytest.approx(1 / 83.0 / physics.PHYSICS_STEPS_PER_TICK)
    assert robot.model.opt.timestep == jupp.physics_timestep_s()


def test_gyro_saturates_at_the_adxrs_range(robot):
    sensor = robot.model.sensor(jupp.GYRO_SENSOR)
    assert sensor.cutoff[0] == pytest.approx(np.radians(300.0), rel=1e-3)


def test_standing_robot_loads_its_heel_sensors(robot):
    robot.reset([0.0] * 19)
    for _ in range(50):
        robot.step([0.0] * 19)
    _, _, left, right = robot.read()
    weight = robot.mass_kg * 9.81
    assert left > 0.2 * weight and right > 0.2 * weight
    assert left + right < 1.01 * weight


def test_interface_matches_the_model_kinematics(robot):
    """Leg extension and angles mean in MuJoCo what the interface says."""
    m, d = robot.model, robot.data
    extension, leg_pitch, leg_roll = 0.1, 0.2, 0.1
    left = leg_to_joints(extension, leg_roll, leg_pitch, 0.0, 0.0, 0.0, -1)
    d.qpos[:] = m.qpos0
    d.qpos[robot.joint_qpos[:6]] = left
    mujoco.mj_kinematics(m, d)
    hip = d.xpos[m.body("thigh_left").id]
    ankle = d.xpos[m.body("ankle_link_left").id]
    v = ankle - hip
    spec = jupp.JuppSpec()
    assert np.linalg.norm(v) == pytest.approx((1 - extension) * spec.leg_length_m)
    assert np.arctan2(v[0], -v[2]) == pytest.approx(leg_pitch, abs=0.02)  # forwards
    assert v[1] > 0  # outwards, to the left for the left leg
    # feet angles zero: the sole stays parallel to the trunk
    foot_z = d.xmat[m.body("foot_left").id].reshape(3, 3)[:, 2]
    assert foot_z == pytest.approx([0.0, 0.0, 1.0], abs=1e-9)


def test_shipped_xml_is_current():
    shipped = resources.files("gaitopt.robots").joinpath("jupp.xml").read_text()
    assert shipped == jupp.build_mjcf(), (
        "regenerate: python -m gaitopt.robots.jupp > src/gaitopt/robots/jupp.xml"
    )


def test_docs_show_the_current_spec():
    from pathlib import Path

    doc = Path(__file__).resolve().parents[2] / "docs" / "robot.md"
    if not doc.exists():
        pytest.skip("docs/ not shipped with this installation")
    assert jupp.spec_table() in doc.read_text(), (
        "update docs/robot.md from `python -m gaitopt.robots.jupp --table`"
    )


def test_constraint_islands_off_changes_no_result():
    """The model switches MuJoCo's constraint islands off: one robot is one island, and
    finding it every step only costs time (docs/BENCHMARKS.md). With islands on, the
    same trials (a walk, a fall) give bit-identical outcomes."""
    import dataclasses

    from gaitopt.params import DEFAULTS
    from gaitopt.sim.trial import TrialDefinition, run_trial

    island = int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
    robot = SimRobot()
    assert robot.model.opt.disableflags & island
    falling = DEFAULTS.replace(a_swing=0.2, psi=2.4)
    cases = [(DEFAULTS, 0, 8.0), (falling, 1, 8.0)]

    def outcomes() -> list[dict]:
        out = []
        for params, seed, limit_s in cases:
            o = run_trial(params, TrialDefinition(time_limit_s=limit_s), seed, robot=robot)
            out.append({k: v for k, v in dataclasses.asdict(o).items() if k != "wall_s"})
        return out

    off = outcomes()
    robot.model.opt.disableflags &= ~island
    on = outcomes()
    assert [o["reason"] for o in off] == ["timeout", "fell"]
    assert on == off
