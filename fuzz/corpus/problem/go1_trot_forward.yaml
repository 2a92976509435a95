name: go1_trot_forward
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
  gait: trot
  cycles: 3
  goal: {displacement: [1.0, 0, 0]}
  settle: 0.2
  phase_duration: 0.3
  segments: 3
  degree: 3
  friction: 0.7
  clearance: 0.08
