# expect: mpc.time_limit: time_limit must be positive
# The Go1 standing for 10 s under the MPC (single rigid body, 50 Hz of simulated time) and
# the whole-body controller (1 kHz) in MuJoCo. `galileo mpc examples/scenarios/go1_stand.yaml`.
robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FR_foot, FL_foot, RR_foot, RL_foot]]
  phase_duration: 0.3
mpc:
  time_limit: -1
  horizon_phases: 2
  segments: 2
  degree: 2  # as go1_trot_forward.yaml
  rate: 50
  real_time_iteration: true  # one full-step QP per cycle (docs/mpc.md)
  compute_delay: true
duration: 10.0
