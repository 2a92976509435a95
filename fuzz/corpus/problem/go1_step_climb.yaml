name: go1_step_climb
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
  cycles: 4
  goal: {displacement: [0.6, 0, 0.1]}
  settle: 0.2
  finish: 0.3
  phase_duration: 0.3
  segments: 3
  degree: 3
  friction: 0.7
  clearance: 0.05
  terrain:
    margin: 0.02
    regions:
      - {height: 0.0, vertices: [[-0.6, -0.5], [0.30, -0.5], [0.30, 0.5], [-0.6, 0.5]]}
      - {height: 0.1, vertices: [[0.36, -0.5], [1.2, -0.5], [1.2, 0.5], [0.36, 0.5]]}
