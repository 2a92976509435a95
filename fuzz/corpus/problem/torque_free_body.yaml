name: torque_free_body
solver:
  tolerance: 1.0e-12
  constraint_tolerance: 1.0e-12
phases:
  - name: coast
    dynamics: {type: rigid_body_attitude, inertia: [1, 1, 2]}
    segments: 4
    degree: 6
    duration: 3.0
    initial_state: [1, 0, 0, 0, 0.3, 0, 0.6]
    control_bounds: {lower: [0, 0, 0], upper: [0, 0, 0]}
