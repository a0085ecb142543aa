# Drawn at random (tools/random_motions.py, seed 2027): a box [0.095, 0.112, 0.095] swinging 0.41 m on axis [0.07, 0.93, -0.36] at 0.10 Hz (peak 0.26 m/s).
# Parked true clearance over 60 s: start 0.138 m, goal 0.299 m; at its appearance, from the arm crossing: 0.375 m.
name: r3_09_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: box
  size: [0.095, 0.112, 0.095]
  appear_time_s: 5.748
  harmonic:
    center: [0.573, 0.016, 0.74]
    axis: [0.069, 0.932, -0.357]
    amplitude_m: 0.413
    frequency_hz: 0.101
    phase_rad: 4.961
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
