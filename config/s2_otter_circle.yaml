# SPEC §6, S2: Otter-like vessel (paper's reduced parameters) on a circle against the wind.
name: s2_otter_circle
description: Otter-like vessel (a=0.58, b=-1.72, c=1.8) on a 20 m circle, wind (0, -50).
duration_s: 120.0
settle_after_s: 60.0
control_period_s: 0.01
vessel:
  model: reduced
  a: 0.58
  b: -1.72
  c: 1.8
  beta_u: 10.0
  beta_v: 15.0
  gamma: 1.0
initial_state: {x: 35.0, y: 0.0, psi: 1.5707963267948966, u: 0.0, v: 0.0, r: 0.0}
disturbances:
  wind: {mean: [0.0, -50.0]}
reference:
  type: circle
  centre: [0.0, 0.0]
  radius: 20.0                  # [m]
  omega: 0.1                    # [rad/s], counter-clockwise
controller:
  law: heol
  beta: 10.0                    # beta_u, the paper's choice
  Kp: 1.0
  Kd: 2.0
  window_s: 0.1
autopilot:
  type: pd
  k_psi: 100.0
  k_r: 20.0
