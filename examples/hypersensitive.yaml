# Hypersensitive problem (Rao and Mease 2000): x' = -x^3 + u, x(0) = 1.5,
# x(50) = 1, J = 1/2 int (x^2 + u^2). J* = 1.3308069049. The solution has boundary layers
# at both ends and is flat in between: short segments near the ends carry the accuracy.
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
