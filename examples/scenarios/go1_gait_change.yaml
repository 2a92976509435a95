# The gait changed at run time: the Go1 stands, trots forward at 0.4 m/s from 1 s, and
# stands again from 3.5 s, each plan applied after its measured MPC cycle. A command's
# `gait` takes over at the running gait's next phase boundary.
robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FR_foot, FL_foot, RR_foot, RL_foot]]
  phase_duration: 0.3
mpc:
  degree: 2  # as go1_trot_forward.yaml
  real_time_iteration: true  # one full-step QP per cycle (docs/mpc.md)
duration: 5.0
# Ramped at 1 m/s^2: the steps to 0.4 m/s and back tilted the base 0.17 rad, ramped 0.07.
command_ramp: {forward: 1.0}
commands:
  - {time: 0.0, forward: 0.0}
  - {time: 1.0, forward: 0.4, gait: {cycle: [[FL_foot, RR_foot], [FR_foot, RL_foot]]}}
  - {time: 3.5, forward: 0.0, gait: {cycle: [[FR_foot, FL_foot, RR_foot, RL_foot]], phase_duration: 0.5}}
