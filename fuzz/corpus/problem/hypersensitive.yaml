name: hypersensitive
solver:
  tolerance: 1.0e-10
phases:
  - name: horizon
    dynamics: hypersensitive
    segments: 12
    degree: 6
    segment_fractions: [0.2, 0.4, 1, 2, 8, 38.4, 38.4, 8, 2, 1, 0.4, 0.2]
    duration: 50.0
    initial_state: [1.5]
    final_state: [1.0]
    running_cost: {type: quadratic, state_weights: [1], control_weights: [1]}
