# go1_trot_forward.yaml on the cheaper model: the Go1 as a single rigid body with its
# home-pose inertia and massless legs, the feet as points moved by velocity controls and kept
# within a box of the home stance. Same schedule: after 0.2 s on all feet, six alternating
# diagonal pairs of 0.3 s, ending at rest 1 m ahead. Friction 0.7.
name: go1_trot_forward_srb
solver:
  tolerance: 1.0e-6
  constraint_tolerance: 1.0e-6
  max_iterations: 500
schedule:
  type: gait
  dynamics:
    type: single_rigid_body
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
