# Drawn at random (tools/random_motions.py, seed 2029): a sphere [0.049] swinging 0.33 m on axis [-0.52, 0.28, -0.81] at 0.45 Hz (peak 0.92 m/s).
# Parked true clearance over 60 s: start 0.306 m, goal 0.162 m; at its appearance, from the arm crossing: 0.055 m.
name: r5_07_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.049]
  appear_time_s: 1.567
  harmonic:
    center: [0.709, -0.139, 0.438]
    axis: [-0.515, 0.281, -0.81]
    amplitude_m: 0.329
    frequency_hz: 0.447
    phase_rad: 0.123
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
