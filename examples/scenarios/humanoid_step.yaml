# The humanoid stepping in place for 10 s: double support, left sole only, double support,
# right sole only, 0.4 s each. The MPC plans a wrench on each sole, the WBC holds a stance
# sole at its corners and lifts the other. Its horizon is four phases (1.6 s), so that it
# sees the next single support coming: with two or three the CoM was not over the stance
# sole in time and the humanoid fell in the second. Plans apply at once: with the compute
# delay the real-time iteration's plans diverged in a single support; it fell at 4.6 and
# 4.7 s, even with the prepared feedback (median 8 ms).
robot:
  model: ../../models/humanoid/humanoid.xml
  soles: [l_sole, r_sole]
gait:
  cycle: [[l_sole, r_sole], [l_sole], [l_sole, r_sole], [r_sole]]
  phase_duration: 0.4
planner:
  weights: {momentum: 100}
mpc:
  horizon_phases: 4
  real_time_iteration: true  # one full-step QP per cycle (docs/mpc.md)
  compute_delay: false
duration: 10.0
