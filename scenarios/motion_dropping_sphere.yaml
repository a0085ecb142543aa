# A sphere (8 cm) bobbing vertically at 0.25 Hz above the middle of the crossing path,
# down to z = 0.5 m (0.55 m/s at its fastest); it appears at 4 s, while the arm crosses.
# Written for predictive mode after its development, run first on 41c8224 (README).
name: motion_dropping_sphere
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: ball
  shape: sphere
  size: [0.08]
  appear_time_s: 4.0
  harmonic:
    center: [0.45, 0.0, 0.85]
    axis: [0, 0, 1]
    amplitude_m: 0.35
    frequency_hz: 0.25
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
