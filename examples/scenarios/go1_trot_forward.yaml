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
  # Degree 2: each plan 2.5 ms after its measurement (median) with 1.9 ms of preparation
  # before it, against 6-7 ms after 4-5 ms at degree 3 (before the QP warm starts).
  degree: 2
  # 200 Hz: a prepared feedback (2.5 ms, p95 2.9) and the next preparation (1.9 ms, p95 2.0)
  # fit in its 5 ms: the MPC updated at 1707 of the 1732 ticks outside the phases' last
  # 40 ms. 5.10 m in the 10 s, against 4.94 m at 100 Hz and 4.79 m at 50 Hz.
  rate: 200
  backend: ocp_sqp
  # The real-time iteration: one full-step QP per cycle from the shifted previous plan. Full
  # SQP solves (4-5 iterations, 20-30 after a phase switch) came out up to 0.3 s late with
  # the compute delay; bounded at 10 iterations it trotted at 0.45 m/s, at 49 ms per cycle.
  real_time_iteration: true
duration: 10.0
# The command the MPC gets rises at 1 m/s^2: the step from rest to 0.5 m/s pitched the base
# 0.21-0.22 rad at the start, ramped it stays within 0.11-0.12 rad, as the steady trot.
command_ramp: {forward: 1.0}
commands:
  - {time: 0.0, forward: 0.0}
  - {time: 0.6, forward: 0.5}
