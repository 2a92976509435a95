# Two-phase "interior point" problem (MISER3; the PSOPT examples): x' = u,
# J = int_0^1 (x^2 + u^2), x(0) = 1, x(0.75) = 0.9, x(1) = 0.75, -1 <= x, u <= 1,
# continuity of x at t = 0.75. Analytic optimum J* = 0.9205314415.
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
