name: van_der_pol
solver:
  tolerance: 1.0e-10
phases:
  - name: damp
    dynamics: {type: van_der_pol, mu: 1.0}
    segments: 10
    degree: 5
    duration: 5.0
    initial_state: [1.0, 0.0]
    control_bounds: {lower: [-1], upper: [1]}
    running_cost: {type: quadratic, state_weights: [1, 1], control_weights: [1]}
