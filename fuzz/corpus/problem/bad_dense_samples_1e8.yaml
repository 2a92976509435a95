# Brachistochrone (Bernoulli 1696): the fastest frictionless descent from (0, 0) to (2, 2)
# (y points down) under g = 9.8. Analytic optimum: tf* = 0.824759143157 (a cycloid).
name: brachistochrone
backend: ipopt
solver:
  tolerance: 1.0e-12
  constraint_tolerance: 1.0e-12
phases:
  - name: descent
    dynamics: {type: brachistochrone, g: 9.8}
    segments: 4
    degree: 8
    duration: {lower: 0.1, upper: 5.0, guess: 1.0}
    initial_state: [0, 0, 0]
    final_state: [2, 2, null]       # v(tf) free
    control_bounds: {lower: [-3.2], upper: [3.2]}
    guess:
      state: [[0, 0, 0], [2, 2, 6]]
      control: [[1.5], [0.5]]
    terminal_cost: {type: duration}  # minimize tf
output: {dense_samples: 100000000}
