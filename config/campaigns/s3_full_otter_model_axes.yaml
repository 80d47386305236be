# The model axes of s3_boat_and_site_full_otter.yaml alone (told m_u, beta, I_r x0.5-x2),
# HEOL against flatness + PID, on Fossen's full 6-DOF Otter through a plain driver (no yaw
# priority, the propellers' own thrust curve), RTK block, seeds 1-3. HEOL is told the
# diagonal 3-DOF reduction and the boat's CG (vessel.cg_x_m, 0.153 m). 78 runs, about
# 25 min on 2 cores (resumable):
#   heol-usv sweep config/campaigns/s3_full_otter_model_axes.yaml --out doc/campaigns/s3_full_otter_model_axes
name: s3_full_otter_model_axes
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
  controller.m_u: {scale: [0.5, 0.7, 1.4, 2.0]}
  controller.beta: {scale: [0.5, 0.7, 1.4, 2.0]}
  autopilot.I_r: {scale: [0.5, 0.7, 1.4, 2.0]}
metrics: [rms_error_m, rms_cross_track_m, limit_share]
thresholds: {rms_error_m: 0.05}
timeout_s: 900
