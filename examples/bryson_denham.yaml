# Bryson-Denham (Bryson and Ho 1975): the double integrator from (0, 1) to (0, -1) in one second
# with x1 <= l = 1/9, minimizing 1/2 int u^2 (carried as the third state). Analytic optimum
# J* = 4 / (9 l) = 4, with a boundary arc x1 = l on [3l, 1 - 3l]. The arc's corners make the
# solution non-smooth, so accuracy comes from segments; a mesh with knots at t = 1/3 and 2/3
# (any multiple of 3 segments) resolves it exactly.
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
