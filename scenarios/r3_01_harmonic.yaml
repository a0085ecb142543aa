# Drawn at random (tools/random_motions.py, seed 2027): a box [0.099, 0.068, 0.11] swinging 0.20 m on axis [-0.59, -0.39, -0.7] at 1.07 Hz (peak 1.37 m/s).
# Parked true clearance over 60 s: start 0.090 m, goal 0.234 m; at its appearance, from the arm crossing: 0.030 m.
name: r3_01_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: box
  size: [0.099, 0.068, 0.11]
  appear_time_s: 1.145
  harmonic:
    center: [0.621, 0.133, 0.466]
    axis: [-0.593, -0.392, -0.703]
    amplitude_m: 0.204
    frequency_hz: 1.068
    phase_rad: 6.041
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
