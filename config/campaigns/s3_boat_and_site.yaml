# A boat and a site S3 was not tuned for (issue 19), on this project's 3-DOF Otter: HEOL
# against flatness + PID and LOS + PID, S3 with the RTK block of SPEC §8, 3 seeds. One
# axis at a time: the controllers told m_u, beta, I_r wrong (the plant keeps its own), the
# propeller lag told 0 / right / x3, a current of 0.2 or 0.4 m/s and a mean wind of 15 or
# 30 N toward 8 directions (S3 itself: 0.3 m/s toward 30 deg, 20 N toward 225 deg). LOS
# follows the path, not the clock: read it on rms_cross_track_m. The same axes on Fossen's
# full Otter: s3_boat_and_site_full_otter.yaml.
# 50 levels (the base case, then 49) x 3 controllers x 3 seeds = 450 runs, about 30 min
# on 2 cores:
#   heol-usv sweep config/campaigns/s3_boat_and_site.yaml --out out/sweep-s3_boat_and_site
# The summary marks a case whose actuators sat at a limit for over 10 % of the lap, and
# ends with the verdict against each baseline.
name: s3_boat_and_site
design: one_at_a_time
scenarios: [s3_otter_figure8]
controllers: [heol, flatness-pid, los-pid]
seeds: [1, 2, 3]
set:
  disturbances.noise.position_std: 0.02
  disturbances.noise.heading_std: 0.005236
  disturbances.noise.velocity_std: 0.03
  disturbances.noise.yaw_rate_std: 0.01
axes:
  controller.m_u: {scale: [0.5, 0.7, 1.4, 2.0]}
  controller.beta: {scale: [0.5, 0.7, 1.4, 2.0]}
  autopilot.I_r: {scale: [0.5, 0.7, 1.4, 2.0]}
  controller.actuator_lag_s+autopilot.actuator_lag_s: {scale: [0.0, 1.0, 3.0]}
  disturbances.current: {norm: [0.0, 0.2, 0.4], toward_deg: [0, 45, 90, 135, 180, 225, 270, 315]}
  disturbances.wind.mean: {norm: [0.0, 15.0, 30.0], toward_deg: [0, 45, 90, 135, 180, 225, 270, 315]}
metrics: [rms_error_m, rms_cross_track_m, limit_share]
thresholds: {rms_error_m: 0.05}
timeout_s: 300
