phases:
  - dynamics: {type: pendulum, length: 0.5}
    segments: 4
    degree: 5
    duration: 2.0
    initial_state: [0, 0]
    final_state: [1, 0]
    running_cost: {type: quadratic, control_weights: [1]}
