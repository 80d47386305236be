# S5 (a surveyor's run: lawnmower behind a 10 Hz receiver, re-task, pause, hold) across the
# envelope, issue 35: the current and the wind from other directions (S5: toward 30 and
# 225 deg), the model told wrong x0.5 / x2 (m_u, beta, I_r), on the 3-DOF and on Fossen's
# full Otter; HEOL against LOS + PID and flatness + PID, seeds 41-42 (never used for any
# choice). The metric is the boat off the lines the user planned, over the legs' middles.
# One at a time: 2 vessels x 11 cases x 3 controllers x 2 seeds = 132 runs, about 25 min
# on 2 cores (resumable):
#   heol-usv sweep config/campaigns/s5_envelope.yaml --out doc/campaigns/s5_envelope
name: s5_envelope
design: one_at_a_time
scenarios:
  - name: s5_3dof
    scenario: s5_otter_survey_mission
    set: {}
  - name: s5_full_otter
    scenario: s5_otter_survey_mission
    set: {vessel.model: otter_fossen_6dof}
controllers: [heol, los-pid, flatness-pid]
seeds: [41, 42]
axes:
  disturbances.current: {norm: [0.3], toward_deg: [120, 210, 300]}
  disturbances.wind.mean: {norm: [20.0], toward_deg: [45, 135, 315]}
  controller.m_u+controller.beta: {scale: [0.5, 2.0]}
  autopilot.I_r: {scale: [0.5, 2.0]}
metrics: [rms_line_cross_track_m, max_line_cross_track_m, limit_share]
thresholds: {rms_line_cross_track_m: 0.05}
timeout_s: 900
