# The Go1 trotting in place (diagonal pairs, 0.3 s phases) under the MPC and the whole-body
# controller in MuJoCo, with a 6 N s lateral push at 2 s. Plans apply at once: this machine's
# MPC takes about 90 ms a solve (docs/mpc.md), and with that delay the push knocks the Go1
# over (measured: down at 3.8 s, 5 MPC updates failed).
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
  degree: 3
  rate: 50
  max_iterations: 30
  compute_delay: false
duration: 4.0
commands:
  - {time: 0.0, forward: 0.0}
pushes:
  - {time: 2.0, duration: 0.1, force: [0, 60, 0]}
