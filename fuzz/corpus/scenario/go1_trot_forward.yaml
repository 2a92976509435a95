robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FL_foot, RR_foot], [FR_foot, RL_foot]]
  phase_duration: 0.3
mpc:
  horizon_phases: 2
  segments: 2
  degree: 3
  rate: 50
  backend: ocp_sqp
  max_iterations: 10
duration: 10.0
commands:
  - {time: 0.0, forward: 0.0}
  - {time: 0.6, forward: 0.5}
