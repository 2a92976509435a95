phases:
  - dynamics: integrator
    segments: many
    duration: -1
