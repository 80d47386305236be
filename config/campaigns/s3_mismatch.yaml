# S3 with RTK-grade noise: odometry rate and model mismatch (the controller's beta and
# m_u, the autopilot's I_r against Fossen's Otter: 0.907 1/s, 85.5 kg, 42.65 kg m^2).
name: s3_mismatch
scenarios: [s3_otter_figure8]
controllers: [heol, flatness-pid, los-pid]
seeds: [1]
set:
  integration_step_s: 0.01
  disturbances.noise.position_std: 0.02
  disturbances.noise.heading_std: 0.005236
  disturbances.noise.velocity_std: 0.03
  disturbances.noise.yaw_rate_std: 0.01
axes:
  control_period_s: [0.01, 0.02, 0.05]
  controller.beta: [0.45, 0.907, 1.8]
  controller.m_u: [68.4, 85.5, 102.6]
  autopilot.I_r: [34.1, 42.65, 51.2]
metrics: [rms_error_m, time_at_limit_s]
thresholds: {rms_error_m: 0.05}
timeout_s: 300
