# Issue 6, S3: Fossen's Otter (physical parameters, two propellers with limits and lag) on a
# figure-eight, with gusting wind and a current.
name: s3_otter_figure8
description: Fossen's Otter on a 60 m x 30 m figure-eight at 1.5 m/s top speed, gusting wind about 20 N, current 0.3 m/s at 30 deg.
duration_s: 360.0                # two laps (one lap: 177.7 s)
settle_after_s: 177.7            # the metrics count from the second lap
control_period_s: 0.01
vessel:
  model: otter_fossen            # 55 kg hull + payload, propellers at +-0.395 m
  payload_kg: 25.0
initial_state: {x: 0.0, y: 0.0, psi: 0.7853981633974483, u: 0.0, v: 0.0, r: 0.0}
disturbances:
  wind: {mean: [-14.142, -14.142], gust_std: 5.0, period_min_s: 3.0, period_max_s: 60.0, seed: 3}
  current: [0.2598, 0.15]       # 0.3 m/s towards 30 deg (ENU)
reference:
  type: figure8
  centre: [0.0, 0.0]
  length: 60.0
  width: 30.0
  speed: 1.5
controller:
  law: heol
  Kp: 1.0
  Kd: 2.0                        # double pole at -1 (as S1, S2)
  # Real sensors (issue 10): the velocity estimator, its windows from the declared
  # velocity noise (RTK-grade 0.03 m/s -> 0.30 s along the heading at fhat_std 0.07, 0.42 s
  # across it at fhat_std_across 0.04). SPEC's position kernel: estimator: position,
  # window_s: 0.1, fhat_std_across: 0 (one window).
  estimator: velocity
  velocity_std: 0.03
  window_s: 0.0
  fhat_std: 0.07                 # [m/s^2] F_hat's noise along the heading: the surge force
                                 # answers it at once, m_u x 0.07 = 6 N
  fhat_std_across: 0.04          # [m/s^2] across it: psi* moves by fhat_std_across / |q|
                                 # (|q| about 0.9 m/s^2 here): 0.044 rad, and the heading
                                 # loop answers only below its 0.36 Hz
  # No bound tuned on a run: F_hat stays within the thrust's authority (surge_force_max /
  # m_u = 2.8 m/s^2), the heading error within the yaw moment's (yaw_moment_max / (I_r
  # k_psi) = 0.34 rad, the autopilot's heading_error_max), and the estimator is told only
  # what q gives along a heading within that reach (heading_reach_rad): a turn still to come
  # is not read as disturbance (control/defaults.py derives all three from the limits).
  actuator_lag_s: 0.1            # the propellers' time constant: F_hat sees what they deliver
autopilot:
  type: pid                      # issue 19: the integral carries the yaw the model misses
  k_psi: 5.0625                  # (I_r, the yaw damping told x0.5-x2); PD part a double pole
  k_r: 4.5                       # at -2.25 rad/s: faster than the outer loop (-1), slow
                                 # enough that RTK-grade noise on psi* keeps the propellers
                                 # off their limits (-3: a quarter of the lap)
  k_i: 2.0                       # poles -3.06, -0.72 +- 0.37j; integral_limit from the yaw
                                 # limit (a quarter of it), and the guidance sends psi* ahead
                                 # by k_r/k_psi times the turn rate (control/defaults.py)
