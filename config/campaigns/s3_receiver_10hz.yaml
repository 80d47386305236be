# S3 behind a 10 Hz RTK receiver carried to 50 Hz odometry (gnss_odometry publish_on: imu;
# the simulator's disturbances.noise.fix_period_s), the boat recipe's sensors: does
# declaring the fix period (controller.velocity_period_s 0.1) hold off S3's own boat and
# water? Its level 0 is the fix period not declared. Crossed with the model told wrong
# (m_u, I_r x0.5 / x2) and two weathers S3 was not tuned for; HEOL against flatness +
# PID (which takes no window: its two levels are the same runs), seeds 1-3.
#   heol-usv sweep config/campaigns/s3_receiver_10hz.yaml --out out/sweep-s3_receiver_10hz
name: s3_receiver_10hz
design: product
scenarios: [s3_otter_figure8]
controllers: [heol, flatness-pid]
seeds: [1, 2, 3]
set:
  control_period_s: 0.02
  integration_step_s: 0.01
  disturbances.noise.position_std: 0.02
  disturbances.noise.heading_std: 0.005236
  disturbances.noise.velocity_std: 0.03
  disturbances.noise.yaw_rate_std: 0.01
  disturbances.noise.fix_period_s: 0.1
axes:
  controller.velocity_period_s: [0.0, 0.1]
  controller.m_u+autopilot.I_r: {scale: [0.5, 1.0, 2.0]}
  disturbances.current: {norm: [0.3, 0.4], toward_deg: [135]}
metrics: [rms_error_m, limit_share]
thresholds: {rms_error_m: 0.05}
timeout_s: 300
