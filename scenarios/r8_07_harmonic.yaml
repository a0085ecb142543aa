# Drawn at random (tools/random_motions.py, seed 2032): a box [0.084, 0.108, 0.144] swinging 0.50 m on axis [-0.54, -0.83, -0.13] at 0.07 Hz (peak 0.21 m/s).
# Parked true clearance over 60 s: start 0.092 m, goal -0.070 m; at its appearance, from the arm crossing: 0.008 m.
name: r8_07_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: box
  size: [0.084, 0.108, 0.144]
  appear_time_s: 3.183
  harmonic:
    center: [0.584, 0.071, 0.491]
    axis: [-0.543, -0.829, -0.133]
    amplitude_m: 0.495
    frequency_hz: 0.068
    phase_rad: 1.345
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
