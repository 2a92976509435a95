# Bryson-Denham with a ceiling the optimizer chooses, written with expressions only:
#   x1' = x2, x2' = u, x(0) = (0, 1), x(1) = (0, -1), x1 <= l,
#   J = 1/2 int_0^1 u^2 + c l,  c = 64.
# The ceiling l is a static parameter, used by the path constraint and priced by the
# terminal cost. For l <= 1/6 the control effort is 4 / (9 l) (Bryson and Ho, Applied Optimal
# Control, 1975), so J(l) = 4 / (9 l) + c l is least at l* = 2 / (3 sqrt c) = 1/12, where
# J* = 32/3 (analytic). The boundary arc x1 = l* lies on [3 l*, 1 - 3 l*] = [1/4, 3/4]: eight
# segments put its corners on knots.
name: expr_priced_ceiling
solver:
  tolerance: 1.0e-10
parameters:
  l: {lower: 0.01, upper: 1, guess: 0.2}
phases:
  - name: arc
    dynamics:
      type: expression
      states: [x1, x2]
      controls: [u]
      rates:
        x1: x2
        x2: u
    segments: 8
    degree: 4
    duration: 1.0
    initial_state: [0, 1]
    final_state: [0, -1]
    path_constraints:
      - {type: expression, expression: "x1 - l", upper: 0}   # x1 <= l
    running_cost: {type: expression, expression: "0.5 * u^2"}
    terminal_cost: {type: expression, expression: 64 * l}
