# The humanoid stepping in place for 10 s: double support, left sole only, double support,
# right sole only, 0.4 s each. The MPC plans a wrench on each sole, the WBC holds a stance
# sole at its corners and lifts the other. Its horizon is four phases (1.6 s), so that it
# sees the next single support coming: with two or three the CoM was not over the stance
# sole in time and the humanoid fell in the second. Footholds weigh 1e4 and momentum 1: with
# both at 100, moving a swing sole under the CoM cost less than moving the CoM over the sole,
# the soles stepped inwards until they overlapped, and with the compute delay the plans
# drifted sideways until it fell. Orientation at 1e4: at 1e3, in a stretch of runs where it
# crept forward (docs/mpc.md), it fell once in 6.
robot:
  model: ../../models/humanoid/humanoid.xml
  soles: [l_sole, r_sole]
gait:
  cycle: [[l_sole, r_sole], [l_sole], [l_sole, r_sole], [r_sole]]
  phase_duration: 0.4
planner:
  weights: {momentum: 1, feet: 1.0e4, orientation: 1.0e4}
mpc:
  horizon_phases: 4
  real_time_iteration: true  # one full-step QP per cycle (docs/mpc.md)
duration: 10.0
