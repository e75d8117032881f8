import math

from hypothesis import given
from hypothesis import strategies as st

from gaitopt.gait.kinematics import LegJoints, LegPose, joints_to_pose, pose_to_joints

angle = st.floats(-0.6, 0.6)


@given(
    extension=st.floats(0.0, 0.9),
    leg_roll=angle,
    leg_pitch=angle,
    leg_yaw=angle,
    foot_roll=angle,
    foot_pitch=angle,
    leg_sign=st.sampled_from([-1, 1]),
)
def test_interface_round_trip(
    extension, leg_roll, leg_pitch, leg_yaw, foot_roll, foot_pitch, leg_sign
):
    pose = LegPose(extension, leg_roll, leg_pitch, leg_yaw, foot_roll, foot_pitch)
    back = joints_to_pose(pose_to_joints(pose, leg_sign), leg_sign)
    for name in ("extension", "leg_roll", "leg_pitch", "leg_yaw", "foot_roll", "foot_pitch"):
        assert math.isclose(getattr(back, name), getattr(pose, name), abs_tol=1e-9), name


@given(
    hip_roll=angle,
    hip_pitch=angle,
    # a knee within 1e-3 rad of straight is ill-conditioned: the extension is
    # cos(knee / 2), so recovering the knee through acos loses half the digits (a knee
    # of 1.7e-8 came back as 8.6e-9 in hip and ankle pitch); the straight leg itself has
    # its own test below
    knee=st.floats(1e-3, 2.0),
    ankle_pitch=angle,
    ankle_roll=angle,
    leg_sign=st.sampled_from([-1, 1]),
)
def test_joints_round_trip(hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll, leg_sign):
    joints = LegJoints(0.1, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll)
    back = pose_to_joints(joints_to_pose(joints, leg_sign), leg_sign)
    for name in ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"):
        assert math.isclose(getattr(back, name), getattr(joints, name), abs_tol=1e-9), name


def test_straight_leg_has_straight_knee_and_mirrored_roll():
    left = pose_to_joints(LegPose(leg_roll=0.1), -1)
    right = pose_to_joints(LegPose(leg_roll=0.1), 1)
    assert left.knee == 0.0 and right.knee == 0.0
    # outward for both legs: opposite rotations about +x
    assert left.hip_roll == -right.hip_roll != 0.0
    # the foot stays parallel to the trunk: ankle roll undoes the hip roll
    assert math.isclose(left.hip_roll + left.ankle_roll, 0.0, abs_tol=1e-12)


def test_extension_bends_the_knee_symmetrically():
    j = pose_to_joints(LegPose(extension=1 - math.cos(0.3)), 1)
    assert math.isclose(j.knee, 0.6)
    assert math.isclose(j.hip_pitch, -0.3)
    assert math.isclose(j.ankle_pitch, -0.3)
