# A waypoint chosen by the optimizer, written with expressions only: x' = u from x(0) = 0
# through the waypoint x(1) = w to x(2) = 0, at the cost 1/2 int u^2 dt + 1/2 (w - 1)^2. The
# waypoint w is a static parameter, tied to the first phase's end by a boundary constraint and
# priced by the second phase's terminal cost. Each leg then has u constant, costing w^2 / 2,
# so J(w) = w^2 + (w - 1)^2 / 2: w* = 1/3 and J* = 1/3 (analytic).
name: expr_waypoint_parameter
solver:
  tolerance: 1.0e-12
  constraint_tolerance: 1.0e-12
parameters:
  w: {guess: 0.0}
phases:
  - name: out
    dynamics: &line
      type: expression
      states: [x]
      controls: [u]
      rates: {x: u}
    segments: 1
    degree: 3
    duration: 1.0
    initial_state: [0.0]
    running_cost: &effort {type: expression, expression: "u^2 / 2"}
  - name: back
    dynamics: *line
    segments: 1
    degree: 3
    duration: 1.0
    final_state: [0.0]
    running_cost: *effort
    terminal_cost: {type: expression, expression: "(w - 1)^2 / 2"}
boundary:
  - type: expression
    points: [{phase: out, at: end}]
    expression: p1.x - w
