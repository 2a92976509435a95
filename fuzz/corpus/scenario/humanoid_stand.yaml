robot:
  model: ../../models/humanoid/humanoid.xml
  soles: [l_sole, r_sole]
gait:
  cycle: [[l_sole, r_sole]]
  phase_duration: 0.3
planner:
  weights: {momentum: 100}
duration: 10.0
