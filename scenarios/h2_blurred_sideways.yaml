# A cylinder swinging sideways at 0.25 Hz seen by a poor sensor: 15 Hz, 1.5 cm noise, 100 ms late, 30 % lost.
# Written for predictive mode after its development (tools/heldout2_motions.py).
name: h2_blurred_sideways
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: cylinder
  shape: cylinder
  size: [0.08, 1.0]
  appear_time_s: 3.0
  harmonic:
    center: [0.78, 0.0, 0.5]
    axis: [0, 1, 0]
    amplitude_m: 0.6
    frequency_hz: 0.25
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 15.0, noise_std_m: 0.015, latency_s: 0.1, dropout: 0.3}
speed_scaling: 0.5
duration_s: 60.0
