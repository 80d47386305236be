# SPEC §6, S1: hovercraft tracking a straight line against a constant wind.
name: s1_hovercraft_line
description: Hovercraft (a=1, b=-1, c=0, beta=10, gamma=5) on x*=2t, y*=0, wind (0, -50).
duration_s: 30.0
settle_after_s: 15.0
control_period_s: 0.01          # T_s [s]
vessel:
  model: reduced
  a: 1.0
  b: -1.0
  c: 0.0
  beta_u: 10.0                  # [1/s]
  beta_v: 10.0                  # [1/s]
  gamma: 5.0                    # [1/s]
initial_state: {x: 0.0, y: 10.0, psi: 0.0, u: 0.0, v: 0.0, r: 0.0}
disturbances:
  wind: {mean: [0.0, -50.0]}    # normalized [m/s²], world frame, from t = 0
reference:
  type: line
  start: [0.0, 0.0]
  velocity: [2.0, 0.0]          # [m/s]
controller:
  law: heol
  beta: 10.0
  Kp: 1.0
  Kd: 2.0
  window_s: 0.1                 # T [s]
autopilot:
  type: pd
  k_psi: 100.0
  k_r: 20.0
