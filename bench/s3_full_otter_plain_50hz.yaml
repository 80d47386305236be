# Issue 19's over-the-contract case: S3 on Fossen's full Otter through a plain driver (no yaw
# priority), 50 Hz odometry, clean, 200 s, metrics after 100 s. On the wall clock with the
# installed nodes: heol-usv run bench/s3_full_otter_plain_50hz.yaml --mode realtime
# (--guidance flatness-pid for the baseline); offline: heol-usv simulate on the same file.
name: s3_full_otter_plain_50hz
description: Fossen's Otter on a 60 m x 30 m figure-eight at 1.5 m/s top speed, gusting
  wind about 20 N, current 0.3 m/s at 30 deg.
duration_s: 200.0
settle_after_s: 100.0
control_period_s: 0.02
vessel:
  model: otter_fossen_6dof
  payload_kg: 25.0
  driver: plain
initial_state:
  x: 0.0
  y: 0.0
  psi: 0.7853981633974483
  u: 0.0
  v: 0.0
  r: 0.0
disturbances:
  wind:
    mean:
    - -14.142
    - -14.142
    gust_std: 5.0
    period_min_s: 3.0
    period_max_s: 60.0
    seed: 3
  current:
  - 0.2598
  - 0.15
reference:
  type: figure8
  centre:
  - 0.0
  - 0.0
  length: 60.0
  width: 30.0
  speed: 1.5
controller:
  law: heol
  Kp: 1.0
  Kd: 2.0
  estimator: velocity
  velocity_std: 0.03
  window_s: 0.0
  fhat_std: 0.07
  fhat_std_across: 0.04
  actuator_lag_s: 0.1
autopilot:
  type: pid
  k_psi: 5.0625
  k_r: 4.5
  k_i: 2.0
