# The robustness envelope of S3 (Fossen's Otter, figure-eight) as shipped, against
# flatness + PID and LOS + PID, 3 seeds: velocity noise x odometry latency x stamp jitter
# x gusts, on top of RTK-grade position, heading and yaw-rate noise (the `set` block).
# 324 cases, about 12 min on 2 cores. Odometry rate and model mismatch: s3_mismatch.
name: s3_envelope
scenarios: [s3_otter_figure8]
controllers: [heol, flatness-pid, los-pid]
seeds: [1, 2, 3]
set:
  disturbances.noise.position_std: 0.02
  disturbances.noise.heading_std: 0.005236
  disturbances.noise.yaw_rate_std: 0.01
axes:
  disturbances.noise.velocity_std: [0.0, 0.03, 0.06]
  disturbances.odometry.latency_s: [0.0, 0.05, 0.1]
  disturbances.odometry.stamp_jitter_s: [0.0, 0.005]
  disturbances.wind.gust_std: [5.0, 15.0]
metrics: [rms_error_m, time_at_limit_s]
thresholds: {rms_error_m: 0.05}
timeout_s: 300
