name: two_phase_jump
solver:
  tolerance: 1.0e-12
phases:
  - name: sprint
    dynamics: integrator
    segments: 2
    degree: 3
    duration: {lower: 0.1, upper: 5.0, guess: 1.0}
    initial_state: [0]
    running_cost: {type: quadratic, control_weights: [2]}
    terminal_cost: {type: duration, weight: 1}
    jump: {type: affine, matrix: [[2]], offset: [0]}
  - name: glide
    dynamics: integrator
    segments: 2
    degree: 3
    duration: 1.0
    final_state: [2]
    running_cost: {type: quadratic, control_weights: [2]}
