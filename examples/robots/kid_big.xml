<mujoco model="kid_big">
  <!-- A larger kid-size humanoid written for gaitopt's tests: 0.87 m, 5.35 kg.
       Joint names, order and axes are its own: the right leg is declared first, the
       knees turn about -y and the right leg's roll joints about -x. -->
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="1" conaffinity="0" condim="3" rgba="0.55 0.6 0.7 1"/>
  </default>
  <worldbody>
    <body name="base" pos="0 0 0.44">
      <geom name="hip_plate" type="box" size="0.05 0.075 0.03" pos="0 0 0.01" mass="0.6"/>
      <body name="chest" pos="0 0 0.05">
        <joint name="waist_pitch" axis="0 1 0" range="-0.5 0.5"/>
        <geom name="chest" type="box" size="0.06 0.10 0.15" pos="0 0 0.16" mass="1.2"/>
        <geom name="head" type="sphere" size="0.05" pos="0 0 0.33" mass="0.25"/>
        <site name="imu" pos="0 0 0.12"/>
        <body name="r_upper_arm" pos="0 -0.13 0.27">
          <joint name="r_sho_pitch" axis="0 1 0" range="-2.5 2.5"/>
          <joint name="r_sho_roll" axis="1 0 0" range="-1.5 0.2"/>
          <geom type="capsule" size="0.02" fromto="0 0 0 0 0 -0.15" mass="0.18"/>
          <body name="r_forearm" pos="0 0 -0.15">
            <joint name="r_elbow" axis="0 1 0" range="-2.2 0.1"/>
            <geom type="capsule" size="0.018" fromto="0 0 0 0 0 -0.14" mass="0.12"/>
          </body>
        </body>
        <body name="l_upper_arm" pos="0 0.13 0.27">
          <joint name="l_sho_pitch" axis="0 1 0" range="-2.5 2.5"/>
          <joint name="l_sho_roll" axis="1 0 0" range="-0.2 1.5"/>
          <geom type="capsule" size="0.02" fromto="0 0 0 0 0 -0.15" mass="0.18"/>
          <body name="l_forearm" pos="0 0 -0.15">
            <joint name="l_elbow" axis="0 1 0" range="-2.2 0.1"/>
            <geom type="capsule" size="0.018" fromto="0 0 0 0 0 -0.14" mass="0.12"/>
          </body>
        </body>
      </body>
      <body name="r_hip" pos="0 -0.055 0">
        <joint name="r_hip_z" axis="0 0 1" range="-0.8 0.8"/>
        <geom type="box" size="0.03 0.03 0.02" pos="0 0 0.01" mass="0.15"/>
        <body name="r_hip2">
          <joint name="r_hip_x" axis="-1 0 0" range="-0.6 0.6"/>
          <geom type="box" size="0.035 0.03 0.03" mass="0.2"/>
          <body name="r_thigh">
            <joint name="r_hip_y" axis="0 1 0" range="-1.8 1.2"/>
            <geom type="box" size="0.025 0.03 0.095" pos="0 0 -0.095" mass="0.35"/>
            <body name="r_shin" pos="0 0 -0.19">
              <joint name="r_knee" axis="0 -1 0" range="-2.6 0.05"/>
              <geom type="box" size="0.025 0.03 0.095" pos="0 0 -0.095" mass="0.35"/>
              <body name="r_ankle" pos="0 0 -0.19">
                <joint name="r_ankle_y" axis="0 1 0" range="-1.2 1.2"/>
                <geom type="box" size="0.02 0.02 0.015" mass="0.1"/>
                <body name="r_foot">
                  <joint name="r_ankle_x" axis="-1 0 0" range="-0.6 0.6"/>
                  <geom name="r_sole" type="box" size="0.09 0.05 0.006" pos="0.015 0 -0.044" mass="0.2"
                        friction="0.8 0.02 0.002" rgba="0.1 0.1 0.1 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="l_hip" pos="0 0.055 0">
        <joint name="l_hip_z" axis="0 0 1" range="-0.8 0.8"/>
        <geom type="box" size="0.03 0.03 0.02" pos="0 0 0.01" mass="0.15"/>
        <body name="l_hip2">
          <joint name="l_hip_x" axis="1 0 0" range="-0.6 0.6"/>
          <geom type="box" size="0.035 0.03 0.03" mass="0.2"/>
          <body name="l_thigh">
            <joint name="l_hip_y" axis="0 1 0" range="-1.8 1.2"/>
            <geom type="box" size="0.025 0.03 0.095" pos="0 0 -0.095" mass="0.35"/>
            <body name="l_shin" pos="0 0 -0.19">
              <joint name="l_knee" axis="0 -1 0" range="-2.6 0.05"/>
              <geom type="box" size="0.025 0.03 0.095" pos="0 0 -0.095" mass="0.35"/>
              <body name="l_ankle" pos="0 0 -0.19">
                <joint name="l_ankle_y" axis="0 1 0" range="-1.2 1.2"/>
                <geom type="box" size="0.02 0.02 0.015" mass="0.1"/>
                <body name="l_foot">
                  <joint name="l_ankle_x" axis="1 0 0" range="-0.6 0.6"/>
                  <geom name="l_sole" type="box" size="0.09 0.05 0.006" pos="0.015 0 -0.044" mass="0.2"
                        friction="0.8 0.02 0.002" rgba="0.1 0.1 0.1 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <pair geom1="l_sole" geom2="r_sole"/>
  </contact>
</mujoco>
