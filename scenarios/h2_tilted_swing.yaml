# A sphere (7 cm) swinging at 0.25 Hz on a tilted 3-D line through the path; its low end passes the goal pose.
# Written for predictive mode after its development (tools/heldout2_motions.py).
name: h2_tilted_swing
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: ball
  shape: sphere
  size: [0.07]
  appear_time_s: 3.0
  harmonic:
    center: [0.62, 0.0, 0.6]
    axis: [0.5, 0.6, 0.62]
    amplitude_m: 0.5
    frequency_hz: 0.25
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
