<!-- Unitree Go1, written for Galileo from the numbers of mujoco_menagerie's
     unitree_go1 (BSD-3): kinematics, lumped inertials, joint limits, torque
     limits; primitive collision geoms. Torque-controlled: one motor per joint, ctrl = torque.
     x forward, y left, z up. Legs FR, FL, RR, RL; joints hip (x), thigh (y), calf (y).
     The foot site is the centre of the foot sphere (radius 0.023). Joint damping is 0.1
     (menagerie: 2, for its position servos) so that torque control does not fight it. -->
<mujoco model="go1">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" cone="elliptic" impratio="100"/>
  <default>
    <joint damping="0.1" armature="0.01" frictionloss="0.2"/>
    <geom friction="0.6" margin="0.001" condim="1" rgba="0.3 0.3 0.35 1"/>
    <default class="foot">
      <!-- menagerie softens the feet (solimp 0.015 1 0.031): standing, they sink 17 mm into
           the floor, and a planner's feet (spheres on the floor) would be 17 mm off the
           simulated ones. MuJoCo's default impedance keeps the sinkage near 1 mm. -->
      <geom type="sphere" size="0.023" condim="6" friction="0.8 0.02 0.01" priority="1"
            rgba="0.1 0.1 0.1 1"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" rgba="0.8 0.8 0.8 1"/>
    <body name="trunk" pos="0 0 0.2878">
      <freejoint name="root"/>
      <inertial pos="0.0223 0.002 -0.0005" mass="5.204"
                fullinertia="0.0168128 0.0630095 0.0716547 -2.30e-4 -2.95e-4 -4.19e-5"/>
      <geom name="trunk" type="box" size="0.125 0.04 0.057"/>
      <geom type="cylinder" size="0.058 0.125" pos="0 0.04 0" zaxis="1 0 0"/>
      <geom type="cylinder" size="0.058 0.125" pos="0 -0.04 0" zaxis="1 0 0"/>
      <geom name="head" type="box" size="0.005 0.06 0.05" pos="0.25 0 0"/>
      <site name="imu" pos="0 0 0"/>
      <body name="FR_hip" pos="0.1881 -0.04675 0">
        <joint name="FR_hip_joint" axis="1 0 0" range="-0.863 0.863" damping="0.05"/>
        <inertial pos="-0.0049166 0.00762615 -8.865e-05" mass="0.68" fullinertia="0.00039938 0.000733419 0.000468422 1.46e-05 1.25e-06 -1.58e-06"/>
        <geom type="cylinder" size="0.046 0.02" pos="0 -0.045 0" zaxis="0 1 0"/>
        <body name="FR_thigh" pos="0 -0.08 0">
          <joint name="FR_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <inertial pos="-0.00304722 0.019315 -0.0305004" mass="1.009" fullinertia="0.0045988 0.00468922 0.000817448 -6.14e-05 -0.000228 -0.000611"/>
          <geom type="capsule" size="0.015" fromto="-0.02 0 0 -0.02 0 -0.16"/>
          <geom type="capsule" size="0.015" fromto="-0.02 0 -0.16 0 0 -0.2"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <joint name="FR_calf_joint" axis="0 1 0" range="-2.818 -0.888"/>
            <inertial pos="0.00429862 0.000976676 -0.146197" mass="0.195862" fullinertia="0.00148449 0.00149764 3.60682e-05 -6.2e-07 -1.77e-05 -3.6e-06"/>
            <geom type="capsule" size="0.01" fromto="0 0 0 0.02 0 -0.13"/>
            <geom type="capsule" size="0.01" fromto="0.02 0 -0.13 0 0 -0.2"/>
            <geom name="FR_foot" class="foot" pos="0 0 -0.213"/>
            <site name="FR_foot" pos="0 0 -0.213"/>
          </body>
        </body>
      </body>
      <body name="FL_hip" pos="0.1881 0.04675 0">
        <joint name="FL_hip_joint" axis="1 0 0" range="-0.863 0.863" damping="0.05"/>
        <inertial pos="-0.0049166 -0.00762615 -8.865e-05" mass="0.68" fullinertia="0.00039938 0.000733419 0.000468422 -1.46e-05 1.25e-06 1.58e-06"/>
        <geom type="cylinder" size="0.046 0.02" pos="0 0.045 0" zaxis="0 1 0"/>
        <body name="FL_thigh" pos="0 0.08 0">
          <joint name="FL_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <inertial pos="-0.00304722 -0.019315 -0.0305004" mass="1.009" fullinertia="0.0045988 0.00468922 0.000817448 6.14e-05 -0.000228 0.000611"/>
          <geom type="capsule" size="0.015" fromto="-0.02 0 0 -0.02 0 -0.16"/>
          <geom type="capsule" size="0.015" fromto="-0.02 0 -0.16 0 0 -0.2"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <joint name="FL_calf_joint" axis="0 1 0" range="-2.818 -0.888"/>
            <inertial pos="0.00429862 0.000976676 -0.146197" mass="0.195862" fullinertia="0.00148449 0.00149764 3.60682e-05 -6.2e-07 -1.77e-05 -3.6e-06"/>
            <geom type="capsule" size="0.01" fromto="0 0 0 0.02 0 -0.13"/>
            <geom type="capsule" size="0.01" fromto="0.02 0 -0.13 0 0 -0.2"/>
            <geom name="FL_foot" class="foot" pos="0 0 -0.213"/>
            <site name="FL_foot" pos="0 0 -0.213"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1881 -0.04675 0">
        <joint name="RR_hip_joint" axis="1 0 0" range="-0.863 0.863" damping="0.05"/>
        <inertial pos="0.0049166 0.00762615 -8.865e-05" mass="0.68" fullinertia="0.00039938 0.000733419 0.000468422 -1.46e-05 -1.25e-06 -1.58e-06"/>
        <geom type="cylinder" size="0.046 0.02" pos="0 -0.045 0" zaxis="0 1 0"/>
        <body name="RR_thigh" pos="0 -0.08 0">
          <joint name="RR_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <inertial pos="-0.00304722 0.019315 -0.0305004" mass="1.009" fullinertia="0.0045988 0.00468922 0.000817448 -6.14e-05 -0.000228 -0.000611"/>
          <geom type="capsule" size="0.015" fromto="-0.02 0 0 -0.02 0 -0.16"/>
          <geom type="capsule" size="0.015" fromto="-0.02 0 -0.16 0 0 -0.2"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <joint name="RR_calf_joint" axis="0 1 0" range="-2.818 -0.888"/>
            <inertial pos="0.00429862 0.000976676 -0.146197" mass="0.195862" fullinertia="0.00148449 0.00149764 3.60682e-05 -6.2e-07 -1.77e-05 -3.6e-06"/>
            <geom type="capsule" size="0.01" fromto="0 0 0 0.02 0 -0.13"/>
            <geom type="capsule" size="0.01" fromto="0.02 0 -0.13 0 0 -0.2"/>
            <geom name="RR_foot" class="foot" pos="0 0 -0.213"/>
            <site name="RR_foot" pos="0 0 -0.213"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1881 0.04675 0">
        <joint name="RL_hip_joint" axis="1 0 0" range="-0.863 0.863" damping="0.05"/>
        <inertial pos="0.0049166 -0.00762615 -8.865e-05" mass="0.68" fullinertia="0.00039938 0.000733419 0.000468422 1.46e-05 -1.25e-06 1.58e-06"/>
        <geom type="cylinder" size="0.046 0.02" pos="0 0.045 0" zaxis="0 1 0"/>
        <body name="RL_thigh" pos="0 0.08 0">
          <joint name="RL_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <inertial pos="-0.00304722 -0.019315 -0.0305004" mass="1.009" fullinertia="0.0045988 0.00468922 0.000817448 6.14e-05 -0.000228 0.000611"/>
          <geom type="capsule" size="0.015" fromto="-0.02 0 0 -0.02 0 -0.16"/>
          <geom type="capsule" size="0.015" fromto="-0.02 0 -0.16 0 0 -0.2"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <joint name="RL_calf_joint" axis="0 1 0" range="-2.818 -0.888"/>
            <inertial pos="0.00429862 0.000976676 -0.146197" mass="0.195862" fullinertia="0.00148449 0.00149764 3.60682e-05 -6.2e-07 -1.77e-05 -3.6e-06"/>
            <geom type="capsule" size="0.01" fromto="0 0 0 0.02 0 -0.13"/>
            <geom type="capsule" size="0.01" fromto="0.02 0 -0.13 0 0 -0.2"/>
            <geom name="RL_foot" class="foot" pos="0 0 -0.213"/>
            <site name="RL_foot" pos="0 0 -0.213"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="FR_hip" joint="FR_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor name="FR_thigh" joint="FR_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor name="FR_calf" joint="FR_calf_joint" ctrlrange="-35.55 35.55"/>
    <motor name="FL_hip" joint="FL_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor name="FL_thigh" joint="FL_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor name="FL_calf" joint="FL_calf_joint" ctrlrange="-35.55 35.55"/>
    <motor name="RR_hip" joint="RR_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor name="RR_thigh" joint="RR_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor name="RR_calf" joint="RR_calf_joint" ctrlrange="-35.55 35.55"/>
    <motor name="RL_hip" joint="RL_hip_joint" ctrlrange="-23.7 23.7"/>
    <motor name="RL_thigh" joint="RL_thigh_joint" ctrlrange="-23.7 23.7"/>
    <motor name="RL_calf" joint="RL_calf_joint" ctrlrange="-35.55 35.55"/>
  </actuator>
  <keyframe>
    <!-- Standing: at (thigh, calf) = (0.9, -1.8) the foot centre is 0.2648 below the thigh
         axis, so the trunk at 0.2878 puts the foot spheres (r 0.023) on the floor. -->
    <key name="home" qpos="0 0 0.2878 1 0 0 0 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8"/>
  </keyframe>
</mujoco>
