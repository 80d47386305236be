# The rest of s3_boat_and_site_full_otter.yaml's axes beside the model axes and the strong
# weather (s3_full_otter_model_axes.yaml, s3_full_otter_strong_weather.yaml): a current of
# 0.2 m/s and a mean wind of 15 N, each toward 8 directions, and the actuator lag told
# 0 / right / x3; HEOL against flatness + PID, on Fossen's full 6-DOF Otter through a plain
# driver, RTK block, seeds 1-3. HEOL is told the diagonal 3-DOF reduction and the boat's CG
# (vessel.cg_x_m). 120 runs, about 30 min on 2 cores (resumable):
#   heol-usv sweep config/campaigns/s3_full_otter_moderate_weather.yaml --out doc/campaigns/s3_full_otter_moderate_weather
name: s3_full_otter_moderate_weather
design: one_at_a_time
scenarios:
  - name: s3_full_otter_plain_driver
    scenario: s3_otter_figure8
    set: {vessel.model: otter_fossen_6dof, vessel.driver: plain}
controllers: [heol, flatness-pid]
seeds: [1, 2, 3]
set:
  disturbances.noise.position_std: 0.02
  disturbances.noise.heading_std: 0.005236
  disturbances.noise.velocity_std: 0.03
  disturbances.noise.yaw_rate_std: 0.01
axes:
  controller.actuator_lag_s+autopilot.actuator_lag_s: {scale: [0.0, 1.0, 3.0]}
  disturbances.current: {norm: [0.2], toward_deg: [0, 45, 90, 135, 180, 225, 270, 315]}
  disturbances.wind.mean: {norm: [15.0], toward_deg: [0, 45, 90, 135, 180, 225, 270, 315]}
metrics: [rms_error_m, rms_cross_track_m, limit_share]
thresholds: {rms_error_m: 0.05}
timeout_s: 900
