robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FL_foot, RR_foot], [FR_foot, RL_foot]]
  phase_duration: 0.3
mpc:
  compute_delay: false
duration: 6.0
terrain:
  steps: [{x: 0.6, height: 0.08}, {x: 1.0, height: 0.16}]
  clearance: 0.04
commands:
  - {time: 0.0, forward: 0.0}
  - {time: 0.6, forward: 0.4}
