# Identifying a stiffness, written with expressions only: an undamped spring x'' = -k x
# released from x(0) = 1 at rest must reach x = 0 at t = 1 while still moving inward. The
# stiffness k is a static parameter (a decision variable of the whole problem), bounded to
# [1, 9]; then x = cos(sqrt(k) t), and x(1) = 0 holds only for sqrt(k) = pi / 2 in that range:
# k* = pi^2 / 4 = 2.4674011002723395 (analytic). The objective is k itself, so the optimum is
# that unique feasible value.
name: expr_spring_stiffness
solver:
  tolerance: 1.0e-12
  constraint_tolerance: 1.0e-12
parameters:
  k: {lower: 1, upper: 9, guess: 4}
phases:
  - name: release
    dynamics:
      type: expression
      states: [x, v]
      rates: {x: v, v: -k * x}
    segments: 2
    degree: 10
    duration: 1.0
    initial_state: [1.0, 0.0]
    final_state: [0.0, null]
    state_bounds: {upper: [null, 0.0]}   # moving inward all the way
    terminal_cost: {type: expression, expression: k}
