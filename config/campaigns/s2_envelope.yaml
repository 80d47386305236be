# The robustness envelope of S2 (the paper-like Otter circle, no actuator limits): noise,
# current and gusts against flatness + PID, 3 seeds.
name: s2_envelope
scenarios: [s2_otter_circle]
controllers: [heol, flatness-pid]
seeds: [1, 2, 3]
axes:
  disturbances.noise.position_std: [0.0, 0.001, 0.01]
  disturbances.current: [[0.0, 0.0], [0.3, 0.0], [0.0, 0.6]]
  disturbances.wind.gust_std: [0.0, 10.0, 30.0]
metrics: [rms_error_m, max_error_m]
thresholds: {rms_error_m: 0.1}
timeout_s: 300
