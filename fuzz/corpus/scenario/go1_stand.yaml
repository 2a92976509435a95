robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FR_foot, FL_foot, RR_foot, RL_foot]]
  phase_duration: 0.3
mpc:
  horizon_phases: 2
  segments: 2
  degree: 3
  rate: 50
  max_iterations: 30
  compute_delay: true
duration: 10.0
