# The Go1 trotting forward at 0.5 m/s for 10 s (diagonal pairs, 0.3 s phases) under the MPC
# and the whole-body controller in MuJoCo, each plan applied only after its measured solve
# time (compute delay, the default). It stands for 0.6 s, then trots.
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
  backend: ocp_sqp
  # A work bound of 10 SQP iterations: the solves after a phase switch that take 20-30 come
  # out 0.3 s late with the compute delay, and the robot fell at 2 s.
  max_iterations: 10
duration: 10.0
commands:
  - {time: 0.0, forward: 0.0}
  - {time: 0.6, forward: 0.5}
