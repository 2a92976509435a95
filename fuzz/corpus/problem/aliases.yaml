phases:
  - &c {dynamics: integrator, duration: 1, segments: 2}
  - *c
