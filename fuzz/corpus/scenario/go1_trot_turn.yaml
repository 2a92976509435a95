robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FL_foot, RR_foot], [FR_foot, RL_foot]]
  phase_duration: 0.3
duration: 6.0
commands:
  - {time: 0.0, yaw_rate: 0.0}
  - {time: 0.6, yaw_rate: 0.5}
