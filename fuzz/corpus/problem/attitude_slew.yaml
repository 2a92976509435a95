name: attitude_slew
solver:
  tolerance: 1.0e-10
phases:
  - name: slew
    dynamics: {type: rigid_body_attitude, inertia: [1, 2, 3]}
    segments: 4
    degree: 4
    duration: 2.0
    initial_state: [1, 0, 0, 0, 0, 0, 0]
    final_tangent: [0, 0, 5.235987755982989, 0, 0, 0]
    running_cost: {type: quadratic, control_weights: [2, 2, 2]}
