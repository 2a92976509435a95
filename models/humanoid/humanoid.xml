<!-- A 12-DoF legged humanoid with flat rectangular soles, written for Galileo from the Atlas
     leg numbers (Atlas URDF, BSD-3, MIT Robot Locomotion Group): joint
     origins, axes, ranges and efforts, leg masses and inertias, the 0.2604 x 0.1286 m sole
     0.07645 below the ankle. The upper body is one rigid torso welded to the pelvis (Atlas's
     utorso mass; box inertia); arms are omitted. Torque-controlled. x forward, y left, z up.
     Sites l_sole / r_sole: the centre of each sole's contact rectangle; l_sole_fl ... r_sole_br
     its corners (front/back, left/right), for controllers with point contacts. -->
<mujoco model="humanoid">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" cone="elliptic" impratio="10"/>
  <default>
    <joint damping="0.5" armature="0.05"/>
    <!-- The robot's geoms touch only the world's (conaffinity 0): its thighs overlap the
         pelvis, and their contact held the pelvis against the controller. A 1 mm margin
         makes the soles' contacts exist when they rest on the floor, as the Go1's. -->
    <geom friction="0.9 0.02 0.01" condim="3" rgba="0.6 0.6 0.65 1" contype="1" conaffinity="0"
          margin="0.001"/>
  </default>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" rgba="0.8 0.8 0.8 1" conaffinity="1"/>
    <body name="pelvis" pos="0 0 0.86498">
      <freejoint name="root"/>
      <inertial pos="0.0111 0 0.0271" mass="9.509" diaginertia="0.1244 0.0958 0.1167"/>
      <geom name="pelvis" type="box" size="0.1 0.15 0.06" pos="0 0 0.02"/>
      <body name="torso" pos="0 0 0.3">
        <inertial pos="0 0 0" mass="84.4" diaginertia="2.88 2.39 1.76"/>
        <geom name="torso" type="box" size="0.15 0.2 0.25"/>
        <geom name="head" type="sphere" size="0.11" pos="0 0 0.38"/>
      </body>
      <!-- left leg -->
      <body name="l_uglut" pos="0 0.089 0">
        <joint name="l_leg_hpz" axis="0 0 1" range="-0.174 0.787"/>
        <inertial pos="0 0 0" mass="1.959" diaginertia="0.00257 0.00257 0.00257"/>
        <body name="l_lglut" pos="0 0 0">
          <joint name="l_leg_hpx" axis="1 0 0" range="-0.524 0.524"/>
          <inertial pos="0 0 0" mass="0.898" diaginertia="0.000691 0.00126 0.00106"/>
          <body name="l_uleg" pos="0.05 0.0225 -0.066">
            <joint name="l_leg_hpy" axis="0 1 0" range="-1.612 0.658"/>
            <inertial pos="0 0 -0.21" mass="8.204" diaginertia="0.09 0.09 0.02"/>
            <geom type="capsule" size="0.06" fromto="0 0 -0.03 -0.05 0 -0.34"/>
            <body name="l_lleg" pos="-0.05 0 -0.374">
              <joint name="l_leg_kny" axis="0 1 0" range="0 2.356"/>
              <inertial pos="0.001 0 -0.187" mass="4.515" diaginertia="0.077 0.076 0.01"/>
              <geom type="capsule" size="0.05" fromto="0 0 -0.03 0 0 -0.38"/>
              <body name="l_talus" pos="0 0 -0.422">
                <joint name="l_leg_aky" axis="0 1 0" range="-1 0.7"/>
                <inertial pos="0 0 0" mass="0.125" diaginertia="1.0e-4 1.0e-4 1.0e-4"/>
                <body name="l_foot" pos="0 0 0">
                  <joint name="l_leg_akx" axis="1 0 0" range="-0.8 0.8"/>
                  <inertial pos="0.027 0 -0.067" mass="2.41" diaginertia="0.002 0.007 0.008"/>
                  <geom name="l_sole" type="box" size="0.1302 0.0643 0.01" pos="0.0426 0.0017 -0.06645"/>
                  <site name="l_sole" pos="0.0426 0.0017 -0.07645" size="0.01"/>
                  <site name="l_sole_fl" pos="0.1728 0.0660 -0.07645" size="0.005"/>
                  <site name="l_sole_fr" pos="0.1728 -0.0626 -0.07645" size="0.005"/>
                  <site name="l_sole_bl" pos="-0.0876 0.0660 -0.07645" size="0.005"/>
                  <site name="l_sole_br" pos="-0.0876 -0.0626 -0.07645" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- right leg (mirror of the left in y) -->
      <body name="r_uglut" pos="0 -0.089 0">
        <joint name="r_leg_hpz" axis="0 0 1" range="-0.787 0.174"/>
        <inertial pos="0 0 0" mass="1.959" diaginertia="0.00257 0.00257 0.00257"/>
        <body name="r_lglut" pos="0 0 0">
          <joint name="r_leg_hpx" axis="1 0 0" range="-0.524 0.524"/>
          <inertial pos="0 0 0" mass="0.898" diaginertia="0.000691 0.00126 0.00106"/>
          <body name="r_uleg" pos="0.05 -0.0225 -0.066">
            <joint name="r_leg_hpy" axis="0 1 0" range="-1.612 0.658"/>
            <inertial pos="0 0 -0.21" mass="8.204" diaginertia="0.09 0.09 0.02"/>
            <geom type="capsule" size="0.06" fromto="0 0 -0.03 -0.05 0 -0.34"/>
            <body name="r_lleg" pos="-0.05 0 -0.374">
              <joint name="r_leg_kny" axis="0 1 0" range="0 2.356"/>
              <inertial pos="0.001 0 -0.187" mass="4.515" diaginertia="0.077 0.076 0.01"/>
              <geom type="capsule" size="0.05" fromto="0 0 -0.03 0 0 -0.38"/>
              <body name="r_talus" pos="0 0 -0.422">
                <joint name="r_leg_aky" axis="0 1 0" range="-1 0.7"/>
                <inertial pos="0 0 0" mass="0.125" diaginertia="1.0e-4 1.0e-4 1.0e-4"/>
                <body name="r_foot" pos="0 0 0">
                  <joint name="r_leg_akx" axis="1 0 0" range="-0.8 0.8"/>
                  <inertial pos="0.027 0 -0.067" mass="2.41" diaginertia="0.002 0.007 0.008"/>
                  <geom name="r_sole" type="box" size="0.1302 0.0643 0.01" pos="0.0426 -0.0017 -0.06645"/>
                  <site name="r_sole" pos="0.0426 -0.0017 -0.07645" size="0.01"/>
                  <site name="r_sole_fl" pos="0.1728 0.0626 -0.07645" size="0.005"/>
                  <site name="r_sole_fr" pos="0.1728 -0.0660 -0.07645" size="0.005"/>
                  <site name="r_sole_bl" pos="-0.0876 0.0626 -0.07645" size="0.005"/>
                  <site name="r_sole_br" pos="-0.0876 -0.0660 -0.07645" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="l_leg_hpz" joint="l_leg_hpz" ctrlrange="-275 275"/>
    <motor name="l_leg_hpx" joint="l_leg_hpx" ctrlrange="-530 530"/>
    <motor name="l_leg_hpy" joint="l_leg_hpy" ctrlrange="-840 840"/>
    <motor name="l_leg_kny" joint="l_leg_kny" ctrlrange="-890 890"/>
    <motor name="l_leg_aky" joint="l_leg_aky" ctrlrange="-740 740"/>
    <motor name="l_leg_akx" joint="l_leg_akx" ctrlrange="-360 360"/>
    <motor name="r_leg_hpz" joint="r_leg_hpz" ctrlrange="-275 275"/>
    <motor name="r_leg_hpx" joint="r_leg_hpx" ctrlrange="-530 530"/>
    <motor name="r_leg_hpy" joint="r_leg_hpy" ctrlrange="-840 840"/>
    <motor name="r_leg_kny" joint="r_leg_kny" ctrlrange="-890 890"/>
    <motor name="r_leg_aky" joint="r_leg_aky" ctrlrange="-740 740"/>
    <motor name="r_leg_akx" joint="r_leg_akx" ctrlrange="-360 360"/>
  </actuator>
  <keyframe>
    <!-- Standing with bent knees (hpy, kny, aky) = (-0.5, 1, -0.5): the soles are level and
         0.86498 below the pelvis. -->
    <key name="home" qpos="0 0 0.86498 1 0 0 0  0 0 -0.5 1 -0.5 0  0 0 -0.5 1 -0.5 0"/>
  </keyframe>
</mujoco>
