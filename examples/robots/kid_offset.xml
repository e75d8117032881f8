<mujoco model="kid_offset">
  <!-- A kid-size humanoid written for gaitopt's tests whose leg chain is not Jupp's:
       0.78 m, 3.0 kg, no arm or trunk servos; at the hip the yaw, then the pitch,
       then the roll joint, each on its own offset; the feet are built toes-up by
       0.1 rad, so the ankle pitch's zero is offset. -->
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="1" conaffinity="0" condim="3" rgba="0.8 0.55 0.3 1"/>
    <joint damping="0.06" armature="0.006"/>
  </default>
  <worldbody>
    <body name="Pelvis" pos="0 0 0.40">
      <geom type="box" size="0.04 0.065 0.025" pos="0 0 0.02" mass="0.45"/>
      <body name="Body" pos="0 0 0.045">
        <geom type="box" size="0.05 0.085 0.12" pos="0 0 0.12" mass="0.9"/>
        <geom type="sphere" size="0.045" pos="0 0 0.29" mass="0.12"/>
        <geom type="capsule" size="0.015" fromto="0 0.1 0.2 0 0.1 0.02" mass="0.1"/>
        <geom type="capsule" size="0.015" fromto="0 -0.1 0.2 0 -0.1 0.02" mass="0.1"/>
        <site name="IMU" pos="0.01 0 0.08"/>
      </body>
      <body name="LHipYawLink" pos="0.01 0.05 0">
        <joint name="LHipYaw" axis="0 0 1" range="-0.8 0.8"/>
        <geom type="cylinder" size="0.02 0.01" mass="0.06"/>
        <body name="LHipPitchLink" pos="-0.01 0 -0.025">
          <joint name="LHipPitch" axis="0 1 0" range="-1.8 1.2"/>
          <geom type="box" size="0.02 0.025 0.02" pos="0 0 -0.01" mass="0.08"/>
          <body name="LThigh" pos="0 0 -0.03">
            <joint name="LHipRoll" axis="1 0 0" range="-0.6 0.6"/>
            <geom type="capsule" size="0.02" fromto="0 0 0 0 0 -0.11" mass="0.2"/>
            <body name="LShank" pos="0 0 -0.11">
              <joint name="LKnee" axis="0 1 0" range="-0.05 2.6"/>
              <geom type="capsule" size="0.02" fromto="0 0 0 0 0 -0.14" mass="0.2"/>
              <body name="LAnkleLink" pos="0 0 -0.14">
                <joint name="LAnklePitch" axis="0 1 0" range="-1.2 1.2"/>
                <joint name="LAnkleRoll" axis="1 0 0" range="-0.6 0.6"/>
                <geom type="box" size="0.055 0.038 0.005" pos="0.012 0 -0.035" euler="0 -0.1 0" mass="0.12"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="RHipYawLink" pos="0.01 -0.05 0">
        <joint name="RHipYaw" axis="0 0 1" range="-0.8 0.8"/>
        <geom type="cylinder" size="0.02 0.01" mass="0.06"/>
        <body name="RHipPitchLink" pos="-0.01 0 -0.025">
          <joint name="RHipPitch" axis="0 1 0" range="-1.8 1.2"/>
          <geom type="box" size="0.02 0.025 0.02" pos="0 0 -0.01" mass="0.08"/>
          <body name="RThigh" pos="0 0 -0.03">
            <joint name="RHipRoll" axis="1 0 0" range="-0.6 0.6"/>
            <geom type="capsule" size="0.02" fromto="0 0 0 0 0 -0.11" mass="0.2"/>
            <body name="RShank" pos="0 0 -0.11">
              <joint name="RKnee" axis="0 1 0" range="-0.05 2.6"/>
              <geom type="capsule" size="0.02" fromto="0 0 0 0 0 -0.14" mass="0.2"/>
              <body name="RAnkleLink" pos="0 0 -0.14">
                <joint name="RAnklePitch" axis="0 1 0" range="-1.2 1.2"/>
                <joint name="RAnkleRoll" axis="1 0 0" range="-0.6 0.6"/>
                <geom type="box" size="0.055 0.038 0.005" pos="0.012 0 -0.035" euler="0 -0.1 0" mass="0.12"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
