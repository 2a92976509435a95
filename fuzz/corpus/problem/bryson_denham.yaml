name: bryson_denham
solver:
  tolerance: 1.0e-10
phases:
  - name: arc
    dynamics: bryson_denham
    segments: 9
    degree: 4
    duration: 1.0
    initial_state: [0, 1, 0]
    final_state: [0, -1, null]
    state_bounds:
      upper: [0.1111111111111111, null, null]
    terminal_cost: {type: linear, coefficients: [0, 0, 1]}
