# Drawn at random (tools/random_motions.py, seed 2030): a sphere [0.042] swinging 0.51 m on axis [0.8, -0.48, 0.36] at 0.15 Hz (peak 0.49 m/s).
# Parked true clearance over 60 s: start 0.089 m, goal 0.197 m; at its appearance, from the arm crossing: 0.040 m.
name: r6_03_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.042]
  appear_time_s: 4.213
  harmonic:
    center: [0.721, -0.104, 0.462]
    axis: [0.798, -0.481, 0.364]
    amplitude_m: 0.507
    frequency_hz: 0.155
    phase_rad: 5.41
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
