# S3 on Fossen's full 6-DOF Otter, the rows of doc/tuning.md's "Measured: Fossen's full
# Otter" table: behind the yaw-first allocator and behind a plain driver (no yaw priority,
# the propellers' own thrust curve), clean and with the RTK block, and the plain driver at
# 50 Hz odometry; HEOL against flatness + PID, seeds 1-3 (the clean runs do not depend on
# the seed). 30 runs, about 5 min on 2 cores (resumable):
#   heol-usv sweep config/campaigns/s3_full_otter_rows.yaml --out doc/campaigns/s3_full_otter_rows
name: s3_full_otter_rows
design: one_at_a_time
scenarios:
  - name: yaw_first_clean
    scenario: s3_otter_figure8
    set: {vessel.model: otter_fossen_6dof}
  - name: yaw_first_rtk
    scenario: s3_otter_figure8
    set: {vessel.model: otter_fossen_6dof, disturbances.noise.position_std: 0.02,
          disturbances.noise.heading_std: 0.005236, disturbances.noise.velocity_std: 0.03,
          disturbances.noise.yaw_rate_std: 0.01}
  - name: plain_driver_clean
    scenario: s3_otter_figure8
    set: {vessel.model: otter_fossen_6dof, vessel.driver: plain}
  - name: plain_driver_rtk
    scenario: s3_otter_figure8
    set: {vessel.model: otter_fossen_6dof, vessel.driver: plain,
          disturbances.noise.position_std: 0.02, disturbances.noise.heading_std: 0.005236,
          disturbances.noise.velocity_std: 0.03, disturbances.noise.yaw_rate_std: 0.01}
  - name: plain_driver_50hz_clean
    scenario: s3_otter_figure8
    set: {vessel.model: otter_fossen_6dof, vessel.driver: plain, control_period_s: 0.02}
controllers: [heol, flatness-pid]
seeds: [1, 2, 3]
axes: {}
metrics: [rms_error_m, rms_cross_track_m, limit_share]
timeout_s: 900
