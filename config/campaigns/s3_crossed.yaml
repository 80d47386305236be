# Issue 39: every axis at once, over a scrambled Sobol design (heol_usv_ros/tools/design.py),
# on seeds 31 and 32 (never used for any choice), S3 + SPEC's RTK block, on the 3-DOF Otter
# and on Fossen's full Otter. The model told x 0.5..2 (log-uniform), current 0..0.4 m/s and
# mean wind 0..30 N toward any direction, gusts 0..10 N std.
# Not crossed yet: the odometry rate and a slow receiver (s3_receiver_10hz.yaml), the CG and
# the payload told wrong.
name: s3_crossed
design: sobol
points: 128
design_seed: 39
scenarios:
  - s3_otter_figure8
  - name: s3_full_otter
    scenario: s3_otter_figure8
    set: {vessel.model: otter_fossen_6dof, vessel.driver: plain}
controllers: [heol, flatness-pid]
seeds: [31, 32]
set:
  disturbances.noise.position_std: 0.02
  disturbances.noise.heading_std: 0.005236
  disturbances.noise.velocity_std: 0.03
  disturbances.noise.yaw_rate_std: 0.01
axes:
  controller.m_u: {scale_range: [0.5, 2.0]}
  controller.beta: {scale_range: [0.5, 2.0]}
  autopilot.I_r: {scale_range: [0.5, 2.0]}
  controller.actuator_lag_s+autopilot.actuator_lag_s: {scale_range: [0.5, 2.0]}
  disturbances.current: {norm_range: [0.0, 0.4], toward_range_deg: [0.0, 360.0]}
  disturbances.wind.mean: {norm_range: [0.0, 30.0], toward_range_deg: [0.0, 360.0]}
  disturbances.wind.gust_std: {range: [0.0, 10.0]}
metrics: [rms_error_m, limit_share]
thresholds: {rms_error_m: 0.05}
timeout_s: 300
