# The Go1 trotting and turning in place at 0.5 rad/s for 6 s (compute delay on): the MPC's
# heading follows the integral of the commanded yaw rate, so drift is turned back.
robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FL_foot, RR_foot], [FR_foot, RL_foot]]
  phase_duration: 0.3
mpc:
  degree: 2  # as go1_trot_forward.yaml
  real_time_iteration: true  # one full-step QP per cycle (docs/mpc.md)
duration: 6.0
commands:
  - {time: 0.0, yaw_rate: 0.0}
  - {time: 0.6, yaw_rate: 0.5}
