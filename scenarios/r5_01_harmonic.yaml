# Drawn at random (tools/random_motions.py, seed 2029): a sphere [0.042] swinging 0.42 m on axis [-0.31, 0.51, 0.8] at 0.11 Hz (peak 0.30 m/s).
# Parked true clearance over 60 s: start 0.135 m, goal 0.282 m; at its appearance, from the arm crossing: 0.307 m.
name: r5_01_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.042]
  appear_time_s: 4.629
  harmonic:
    center: [0.603, 0.136, 0.54]
    axis: [-0.312, 0.515, 0.799]
    amplitude_m: 0.418
    frequency_hz: 0.115
    phase_rad: 2.278
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
