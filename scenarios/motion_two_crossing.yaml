# Two obstacles: a thin post (5 cm) swinging in x at 0.33 Hz 12 cm off the seed cylinder's
# line, reaching x = 0.4 m, and a ball (6 cm) swinging sideways at 0.21 Hz across the path.
# Written for predictive mode after its development, run first on 41c8224 (README).
name: motion_two_crossing
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: post
  shape: cylinder
  size: [0.05, 1.0]
  appear_time_s: 3.0
  harmonic:
    center: [1.05, 0.12, 0.5]
    axis: [1, 0, 0]
    amplitude_m: 0.65
    frequency_hz: 0.33
- name: ball
  shape: sphere
  size: [0.06]
  appear_time_s: 6.0
  harmonic:
    center: [0.6, 0.0, 0.6]
    axis: [0, 1, 0]
    amplitude_m: 0.5
    frequency_hz: 0.21
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
