# The 12-DoF humanoid (models/humanoid, flat soles) walking four steps, 0.6 m, on flat
# ground: double support 0.3 s, single support 0.4 s, alternating left and right stance,
# after 0.3 s standing and with 0.5 s of double support at the end, ending at rest.
# Each sole carries a 6-D wrench with its centre of pressure inside the sole.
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
  # Joint rates weighted 100x the default: with light weights the optimizer found motions
  # that keep the soles still only at the collocation points (measured: 15 cm of slip).
  weights: {joint_rate: 1.0}
  degree: 3
  clearance: 0.05
