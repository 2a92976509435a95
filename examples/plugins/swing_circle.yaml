# The swing-up of swing.yaml with the angle on the circle plugin: x = (cos theta, sin theta,
# omega) on circle x R, from hanging (1, 0) to upright (-1, 0). Upright is half a turn from
# hanging either way; by symmetry both ways cost the same, and the optimal cost is swing.yaml's.
name: swing_circle
solver: {tolerance: 1.0e-10, constraint_tolerance: 1.0e-10}
phases:
  - dynamics: {type: circle_pendulum, length: 0.5}
    segments: 16
    degree: 8
    duration: 2.0
    initial_state: [1, 0, 0]
    final_state: [-1, 0, 0]
    running_cost: {type: quadratic, control_weights: [2]}
