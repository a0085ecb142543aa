# The seed cylinder at 0.3 Hz seen by a poor sensor: 20 Hz, 1 cm noise, 60 ms late, a fifth
# of the measurements lost.
# Written for predictive mode after its development, run first on 41c8224 (README).
name: motion_bad_sensor
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: cylinder
  shape: cylinder
  size: [0.1, 1.0]
  appear_time_s: 5.0
  harmonic:
    center: [1.0, 0.0, 0.5]
    axis: [1, 0, 0]
    amplitude_m: 0.7
    frequency_hz: 0.3
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 20.0, noise_std_m: 0.01, latency_s: 0.06, dropout: 0.2}
speed_scaling: 0.5
duration_s: 60.0
