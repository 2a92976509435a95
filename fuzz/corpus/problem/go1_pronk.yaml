name: go1_pronk
solver:
  tolerance: 1.0e-6
  constraint_tolerance: 1.0e-6
  max_iterations: 500
schedule:
  type: gait
  dynamics:
    type: centroidal
    model: ../models/go1/go1.xml
    feet:
      - {site: FR_foot, radius: 0.023}
      - {site: FL_foot, radius: 0.023}
      - {site: RR_foot, radius: 0.023}
      - {site: RL_foot, radius: 0.023}
  gait: pronk
  cycles: 2
  settle: 0.05
  finish: 0.3
  phase_duration: [0.35, 0.15]
  goal: {displacement: [0.3, 0, 0]}
  segments: 3
  degree: 3
  friction: 0.7
