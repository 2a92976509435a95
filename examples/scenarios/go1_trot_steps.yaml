# The Go1 trotting up two 0.08 m steps (risers at x = 0.6 m and 1.0 m) at 0.4 m/s. The
# simulation gets the steps as boxes, the MPC as steppable regions kept 4 cm clear of each
# riser. With the compute delay and the real-time iteration (MPC median 2 ms) it reached
# the top step in 80 of 80 runs once each swing kept the region its plan aimed it at (before,
# 47 of 50: a swing re-aimed over the riser midway). Full SQP solves (50-80 ms) reached it
# in 2 of 3 runs at the time, and Ipopt's slower solves fell at the first step.
robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FL_foot, RR_foot], [FR_foot, RL_foot]]
  phase_duration: 0.3
# The base's orientation weighed 10x the MPC's default: with each plan's guess taking a
# phase's own forces at its end (docs/mpc.md), the default let it pitch 0.32-0.47 rad at the
# second riser in 6 of 6 runs; at 1e4 it stayed within 0.11 rad in 4 of 4, at 0.39 m/s.
planner:
  weights: {orientation: 1.0e4}
mpc:
  degree: 3  # at degree 2 it fell at the first riser (2.1 s)
  real_time_iteration: true  # one full-step QP per cycle (docs/mpc.md)
duration: 6.0
terrain:
  steps: [{x: 0.6, height: 0.08}, {x: 1.0, height: 0.16}]
  clearance: 0.04
commands:
  - {time: 0.0, forward: 0.0}
  - {time: 0.6, forward: 0.4}
