# Effort against a fee that grows with the time taken, written with expressions only: move
# x' = u from 0 to 1 in a free time T at the cost int_0^T (u^2 / 2 + t) dt. The running
# cost depends on t while T is free, so its derivatives in T follow t = T tau. For a given T
# the best control is u = 1 / T, so J(T) = 1 / (2 T) + T^2 / 2, least at T* = 2^(-1/3) =
# 0.7937005259840998 with J* = 3/2 T*^2 = 0.9449407874211550 (analytic).
name: expr_late_fee
solver:
  tolerance: 1.0e-12
  constraint_tolerance: 1.0e-12
phases:
  - name: move
    dynamics:
      type: expression
      states: [x]
      controls: [u]
      rates: {x: u}
    segments: 1
    degree: 3
    duration: {lower: 0.1, upper: 5, guess: 2}
    initial_state: [0.0]
    final_state: [1.0]
    running_cost: {type: expression, expression: "u^2 / 2 + t"}
