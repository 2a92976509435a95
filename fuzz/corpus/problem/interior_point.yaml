name: interior_point
solver:
  tolerance: 1.0e-12
phases:
  - name: first
    dynamics: integrator
    segments: 2
    degree: 8
    duration: 0.75
    initial_state: [1.0]
    final_state: [0.9]
    state_bounds: {lower: [-1], upper: [1]}
    control_bounds: {lower: [-1], upper: [1]}
    running_cost: {type: quadratic, state_weights: [2], control_weights: [2]}
  - name: second
    dynamics: integrator
    segments: 2
    degree: 8
    duration: 0.25
    final_state: [0.75]
    state_bounds: {lower: [-1], upper: [1]}
    control_bounds: {lower: [-1], upper: [1]}
    running_cost: {type: quadratic, state_weights: [2], control_weights: [2]}
