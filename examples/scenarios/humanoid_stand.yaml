# The humanoid standing for 10 s under the MPC and the whole-body controller in MuJoCo, plans
# applied after their solve time (compute delay). The MPC plans a wrench on each sole, the
# WBC holds each sole at its four corner sites. The momentum weighs 100 (at the Go1's 1 the
# humanoid's high CoM drifted over its toes).
robot:
  model: ../../models/humanoid/humanoid.xml
  soles: [l_sole, r_sole]
gait:
  cycle: [[l_sole, r_sole]]
  phase_duration: 0.3
planner:
  weights: {momentum: 100}
mpc:
  real_time_iteration: true  # one full-step QP per cycle (docs/mpc.md)
duration: 10.0
