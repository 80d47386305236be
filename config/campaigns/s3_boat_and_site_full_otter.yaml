# The axes of s3_boat_and_site.yaml on Fossen's full 6-DOF Otter (MSS otter.py: CG offset
# and payload couplings, cross-flow drag), driven through a plain allocation (no yaw
# priority, the propellers' own thrust curve); HEOL is told the diagonal 3-DOF reduction
# and the boat's CG (vessel.cg_x_m).
# 450 runs; the 6-DOF plant costs about 30 s a run: about 2 h on 2 cores
# (resumable: run the same command again after an interruption):
#   heol-usv sweep config/campaigns/s3_boat_and_site_full_otter.yaml
name: s3_boat_and_site_full_otter
design: one_at_a_time
scenarios:
  - name: s3_full_otter_plain_driver
    scenario: s3_otter_figure8
    set: {vessel.model: otter_fossen_6dof, vessel.driver: plain}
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
timeout_s: 900
