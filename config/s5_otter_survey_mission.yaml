# Issue 35, S5: a surveyor's run. Fossen's Otter behind a 10 Hz RTK receiver (50 Hz
# odometry, the fix period declared), in S4's weather, powered on 5 m from a lawnmower of
# 10 m lanes; at 200 s a second survey replaces it from where the boat is, at 420 s a 15 s
# pause and resume, the end held. The mission layer (heol_usv_ros/mission/) plans every
# step with its defaults; bench/survey.py measures it against the planned lines.
name: s5_otter_survey_mission
description: Fossen's Otter on a lawnmower survey from the mission layer (10 m lanes, lines at 1 m/s, U-turns beyond the lines' ends), behind a 10 Hz RTK receiver, re-tasked at 200 s, paused 15 s at 420 s, then held; gusting wind about 20 N, current 0.3 m/s at 30 deg.
duration_s: 985.0                # the last plan at rest at 921 s, then held 60 s
settle_after_s: 20.0
control_period_s: 0.02
integration_step_s: 0.01
vessel:
  model: otter_fossen
  payload_kg: 25.0
initial_state: {x: -3.0, y: -4.0, psi: 0.785398, u: 0.2598, v: -0.15, r: 0.0}
disturbances:
  wind: {mean: [-14.142, -14.142], gust_std: 5.0, period_min_s: 3.0, period_max_s: 60.0, seed: 4}
  current: [0.2598, 0.15]
  noise: {position_std: 0.02, heading_std: 0.005236, velocity_std: 0.03, yaw_rate_std: 0.01, fix_period_s: 0.1, seed: 21}
reference:
  type: mission
  points: [[0, 0], [60, 0], [60, 10], [0, 10], [0, 20], [60, 20], [60, 30], [0, 30], [0, 40], [60, 40]]
  events:
    - {at_s: 200.0, points: [[0, 5], [60, 5], [60, 15], [0, 15], [0, 25], [60, 25], [60, 35], [0, 35]]}
    - {at_s: 420.0, pause_s: 15.0}
controller:
  law: heol
  Kp: 1.0
  Kd: 2.0
  # Real sensors (issue 10): the velocity estimator, its windows from the declared
  # velocity noise (RTK-grade 0.03 m/s -> 0.30 s along the heading at fhat_std 0.07, 0.42 s
  # across it at fhat_std_across 0.04). SPEC's position kernel: estimator: position,
  # window_s: 0.1, fhat_std_across: 0 (one window).
  estimator: velocity
  velocity_std: 0.03
  velocity_period_s: 0.1         # the receiver's fix period (a new velocity each fix)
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
  actuator_lag_s: 0.1
autopilot:
  type: pid                      # issue 19: the integral carries the yaw the model misses
  k_psi: 5.0625                  # (I_r, the yaw damping told x0.5-x2); PD part a double pole
  k_r: 4.5                       # at -2.25 rad/s: faster than the outer loop (-1), slow
                                 # enough that RTK-grade noise on psi* keeps the propellers
                                 # off their limits (-3: a quarter of the lap)
  k_i: 2.0                       # poles -3.06, -0.72 +- 0.37j; integral_limit from the yaw
                                 # limit (a quarter of it), and the guidance sends psi* ahead
                                 # by k_r/k_psi times the turn rate (control/defaults.py)
