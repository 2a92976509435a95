name: free_flyer_drift
solver:
  tolerance: 1.0e-12
  constraint_tolerance: 1.0e-12
phases:
  - name: drift
    dynamics: {type: free_flyer, mass: 1, inertia: [1, 1, 2]}
    segments: 4
    degree: 6
    duration: 3.0
    initial_state: [0, 0, 0, 1, 0, 0, 0, 0.5, 0.2, 0, 0.3, 0, 0.6]
    control_bounds: {lower: [0, 0, 0, 0, 0, 0], upper: [0, 0, 0, 0, 0, 0]}
