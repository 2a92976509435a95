name: humanoid_walk
solver:
  tolerance: 1.0e-6
  constraint_tolerance: 1.0e-6
  max_iterations: 500
schedule:
  type: gait
  dynamics:
    type: centroidal
    model: ../models/humanoid/humanoid.xml
    feet:
      - {site: l_sole, type: flat, half_length: 0.13, half_width: 0.064}
      - {site: r_sole, type: flat, half_length: 0.13, half_width: 0.064}
  gait: walk
  cycles: 2
  settle: 0.3
  finish: 0.5
  phase_duration: [0.3, 0.4]
  goal: {displacement: [0.6, 0, 0]}
  segments: 4
  weights: {joint_rate: 1.0}
  degree: 3
  clearance: 0.05
