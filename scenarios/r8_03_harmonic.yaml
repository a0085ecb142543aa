# Drawn at random (tools/random_motions.py, seed 2032): a cylinder [0.071, 0.977] swinging 0.51 m on axis [-0.87, -0.39, 0.3] at 0.16 Hz (peak 0.50 m/s).
# Parked true clearance over 60 s: start 0.187 m, goal -0.101 m; at its appearance, from the arm crossing: 0.399 m.
name: r8_03_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: cylinder
  size: [0.071, 0.977]
  appear_time_s: 4.279
  harmonic:
    center: [0.724, 0.013, 0.397]
    axis: [-0.869, -0.392, 0.302]
    amplitude_m: 0.506
    frequency_hz: 0.156
    phase_rad: 5.463
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
