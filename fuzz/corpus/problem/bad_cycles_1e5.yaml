# Unitree Go1 trotting 1 m forward: after 0.2 s on all feet, six alternating diagonal pairs
# of 0.3 s (2.0 s in all), ending at rest 1 m ahead. Centroidal dynamics with
# full kinematics; base pose on R^3 x SO(3) (the paper's F_exp). Friction 0.7.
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
  cycles: 100000
  goal: {displacement: [1.0, 0, 0]}
  settle: 0.2
  phase_duration: 0.3
  segments: 3
  degree: 3
  friction: 0.7
  clearance: 0.08
