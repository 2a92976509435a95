# The Go1 trotting up two 0.08 m steps (risers at x = 0.6 m and 1.0 m) at 0.4 m/s. The
# simulation gets the steps as boxes, the MPC as steppable regions kept 4 cm clear of each
# riser. Plans apply at once: with the compute delay (ocp_sqp, MPC median 50-80 ms) it
# reached the top step in 2 of 3 runs bounded at 10 iterations (the third fell at 4.2 s) and
# in 1 of 2 at 30; with Ipopt's slower solves it fell at the first step.
robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FL_foot, RR_foot], [FR_foot, RL_foot]]
  phase_duration: 0.3
mpc:
  compute_delay: false
duration: 6.0
terrain:
  steps: [{x: 0.6, height: 0.08}, {x: 1.0, height: 0.16}]
  clearance: 0.04
commands:
  - {time: 0.0, forward: 0.0}
  - {time: 0.6, forward: 0.4}
