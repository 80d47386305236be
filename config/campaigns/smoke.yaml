# A small campaign for CI: S1 shortened, 2 axes x 2 seeds x 2 controllers = 16 cases.
name: smoke
scenarios: [s1_hovercraft_line]
controllers: [heol, flatness-pid]
seeds: [1, 2]
set:
  duration_s: 6.0
  settle_after_s: 3.0
axes:
  disturbances.noise.velocity_std: [0.0, 0.01]
  disturbances.wind.gust_std: [0.0, 5.0]
metrics: [rms_error_m, max_error_m]
thresholds: {rms_error_m: 1.0}
