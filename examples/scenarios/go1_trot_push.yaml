# The Go1 trotting in place (diagonal pairs, 0.3 s phases) under the MPC and the whole-body
# controller in MuJoCo, with a 6 N s lateral push at 2 s, each plan applied after its
# measured solve time. With Ipopt's slower solves the push knocked the Go1 over.
robot:
  model: ../../models/go1/go1.xml
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  foot_radius: 0.023
gait:
  cycle: [[FL_foot, RR_foot], [FR_foot, RL_foot]]
  phase_duration: 0.3
mpc:
  horizon_phases: 2
  segments: 2
  degree: 2  # as go1_trot_forward.yaml
  rate: 50
  real_time_iteration: true  # one full-step QP per cycle (docs/mpc.md)
duration: 4.0
commands:
  - {time: 0.0, forward: 0.0}
pushes:
  - {time: 2.0, duration: 0.1, force: [0, 60, 0]}
