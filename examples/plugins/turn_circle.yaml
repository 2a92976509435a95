# A full turn on the circle: without gravity (g = 0) the pendulum is a rotor, theta'' = u.
# It starts and ends at rest at the same point (1, 0); final_tangent names the turn (2 pi from
# the start, in the start's chart), which no final_state on the circle can. The minimum of
# the integral of u^2 over T = 2 s for a rest-to-rest turn D is 12 D^2 / T^3 = 6 pi^2, reached
# by u linear in t; degree 3 represents it exactly.
name: turn_circle
solver: {tolerance: 1.0e-10, constraint_tolerance: 1.0e-10}
phases:
  - dynamics: {type: circle_pendulum, g: 0}
    segments: 2
    degree: 3
    duration: 2.0
    initial_state: [1, 0, 0]
    final_tangent: [6.283185307179586, 0]
    running_cost: {type: quadratic, control_weights: [2]}
