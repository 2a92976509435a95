name: lqr_fixed_end
solver:
  tolerance: 1.0e-13
  constraint_tolerance: 1.0e-13
phases:
  - name: horizon
    dynamics: integrator
    segments: 1
    degree: 8
    duration: 2.0
    initial_state: [1.0]
    final_state: [0.5]
    running_cost: {type: quadratic, state_weights: [1], control_weights: [1]}
