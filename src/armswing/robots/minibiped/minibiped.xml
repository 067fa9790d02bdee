<!-- minibiped: a small 16-DoF biped with arms (floating base + 10 joints), written as MJCF.
     It exists to show that armswing is robot-agnostic: different joint names, chain layout,
     joint count and file format from Purple. Masses and inertias are explicit. -->
<mujoco model="minibiped">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <body name="pelvis" pos="0 0 0.45">
      <freejoint name="root"/>
      <inertial pos="0 0 0.12" mass="7.0" diaginertia="0.06 0.05 0.03"/>
      <geom type="box" size="0.06 0.10 0.14" pos="0 0 0.12" rgba="0.2 0.5 0.7 1"/>
      <body name="l_hip" pos="0 0.06 -0.03">
        <joint name="l_hip_r" axis="1 0 0" range="-0.4 0.4"/>
        <inertial pos="0 0 0" mass="0.3" diaginertia="0.0003 0.0003 0.0003"/>
        <body name="l_thigh">
          <joint name="l_hip_p" axis="0 1 0" range="-2.0 0.5"/>
          <inertial pos="0 0 -0.09" mass="1.2" diaginertia="0.004 0.004 0.0008"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.025"/>
          <body name="l_shin" pos="0 0 -0.2">
            <joint name="l_knee_p" axis="0 1 0" range="0 2.3"/>
            <inertial pos="0 0 -0.08" mass="0.7" diaginertia="0.002 0.002 0.0004"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.02"/>
            <body name="l_foot" pos="0 0 -0.24">
              <joint name="l_ankle_p" axis="0 1 0" pos="0 0 0.04" range="-0.9 0.7"/>
              <inertial pos="0.01 0 0.015" mass="0.25" diaginertia="0.0002 0.0004 0.0005"/>
              <geom type="box" size="0.07 0.03 0.01" pos="0.01 0 0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="r_hip" pos="0 -0.06 -0.03">
        <joint name="r_hip_r" axis="1 0 0" range="-0.4 0.4"/>
        <inertial pos="0 0 0" mass="0.3" diaginertia="0.0003 0.0003 0.0003"/>
        <body name="r_thigh">
          <joint name="r_hip_p" axis="0 1 0" range="-2.0 0.5"/>
          <inertial pos="0 0 -0.09" mass="1.2" diaginertia="0.004 0.004 0.0008"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.025"/>
          <body name="r_shin" pos="0 0 -0.2">
            <joint name="r_knee_p" axis="0 1 0" range="0 2.3"/>
            <inertial pos="0 0 -0.08" mass="0.7" diaginertia="0.002 0.002 0.0004"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.02"/>
            <body name="r_foot" pos="0 0 -0.24">
              <joint name="r_ankle_p" axis="0 1 0" pos="0 0 0.04" range="-0.9 0.7"/>
              <inertial pos="0.01 0 0.015" mass="0.25" diaginertia="0.0002 0.0004 0.0005"/>
              <geom type="box" size="0.07 0.03 0.01" pos="0.01 0 0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="l_arm" pos="0 0.13 0.24">
        <joint name="l_shoulder" axis="0 1 0" range="-3.0 1.0"/>
        <inertial pos="0 0 -0.12" mass="0.6" diaginertia="0.003 0.003 0.0003"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.25" size="0.02"/>
      </body>
      <body name="r_arm" pos="0 -0.13 0.24">
        <joint name="r_shoulder" axis="0 1 0" range="-3.0 1.0"/>
        <inertial pos="0 0 -0.12" mass="0.6" diaginertia="0.003 0.003 0.0003"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.25" size="0.02"/>
      </body>
    </body>
  </worldbody>
</mujoco>
