# The Go1 trotting forward at 0.5 m/s for 10 s, as go1_trot_forward.yaml, with the MPC on the
# centroidal model with full kinematics (the state: momentum, base pose, the 12 joints; the
# controls: the feet's forces and the joint rates) instead of the single rigid body. The WBC
# tracks the plan's joints and its feet as MuJoCo's kinematics puts them.
robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FL_foot, RR_foot], [FR_foot, RL_foot]]
  phase_duration: 0.3
mpc:
  dynamics: centroidal
  horizon_phases: 2
  segments: 2
  degree: 2
  rate: 200
  backend: ocp_sqp
  real_time_iteration: true
duration: 10.0
command_ramp: {forward: 1.0}
commands:
  - {time: 0.0, forward: 0.0}
  - {time: 0.6, forward: 0.5}
