# A spherical pendulum (length 0.5 m) on s2 x R^3: the rod direction n is a unit vector,
# never normalized. From hanging straight down with n' = (1, 0, 0) 1/s to at rest 60 degrees
# up towards +y in 2 s, at minimum integral of |u|^2 (u: force per unit mass on the bob).
# The swing leaves every vertical plane. tests/accuracy/spherical_pendulum_test.cpp solves
# it at several references and with the `normalized` formulation, and re-simulates it.
name: spherical_pendulum
solver: {tolerance: 1.0e-10, constraint_tolerance: 1.0e-10}
phases:
  - name: swing
    dynamics: {type: spherical_pendulum, length: 0.5}
    segments: 16
    degree: 8
    duration: 2.0
    initial_state: [0, 0, -1, 1, 0, 0]
    final_state: [0, 0.8660254037844386, -0.5, 0, 0, 0]
    running_cost: {type: quadratic, control_weights: [2, 2, 2]}
