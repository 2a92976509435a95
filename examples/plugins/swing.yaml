# Swing-up with the angle on R: from hanging at rest (theta = 0) to upright at rest
# (theta = pi) in 2 s, at minimum effort (the integral of u^2; the quadratic cost has a 1/2).
# swing_circle.yaml is the same problem with the angle on the circle: the same optimal cost.
name: swing
solver: {tolerance: 1.0e-10, constraint_tolerance: 1.0e-10}
phases:
  - dynamics: {type: pendulum, length: 0.5}
    segments: 16
    degree: 8
    duration: 2.0
    initial_state: [0, 0]
    final_state: [3.141592653589793, 0]
    running_cost: {type: quadratic, control_weights: [2]}
