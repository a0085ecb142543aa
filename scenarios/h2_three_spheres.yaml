# Three spheres (5 cm) on three axes at 0.2, 0.3 and 0.17 Hz, appearing at 2, 4 and 6 s.
# Written for predictive mode after its development (tools/heldout2_motions.py).
name: h2_three_spheres
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: a
  shape: sphere
  size: [0.05]
  appear_time_s: 2.0
  harmonic:
    center: [0.95, 0.12, 0.45]
    axis: [1, 0, 0]
    amplitude_m: 0.45
    frequency_hz: 0.2
- name: b
  shape: sphere
  size: [0.05]
  appear_time_s: 4.0
  harmonic:
    center: [0.78, 0.0, 0.5]
    axis: [0, 1, 0]
    amplitude_m: 0.6
    frequency_hz: 0.3
- name: c
  shape: sphere
  size: [0.05]
  appear_time_s: 6.0
  harmonic:
    center: [0.55, -0.05, 0.85]
    axis: [0, 0, 1]
    amplitude_m: 0.35
    frequency_hz: 0.17
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
