# The humanoid standing for 10 s under the MPC and the whole-body controller in MuJoCo, each
# sole as its four corner points, plans applied after their solve time (compute delay). The
# momentum weighs 100 (the Go1's 1 let the humanoid's high CoM drift over its toes).
robot:
  model: ../../models/humanoid/humanoid.xml
  feet: [l_sole_fl, l_sole_fr, l_sole_bl, l_sole_br, r_sole_fl, r_sole_fr, r_sole_bl, r_sole_br]
gait:
  cycle: [[l_sole_fl, l_sole_fr, l_sole_bl, l_sole_br, r_sole_fl, r_sole_fr, r_sole_bl, r_sole_br]]
  phase_duration: 0.3
planner:
  weights: {momentum: 100}
duration: 10.0
