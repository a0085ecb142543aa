# Drawn at random (tools/random_motions.py, seed 2027): a box [0.154, 0.128, 0.073] swinging 0.26 m on axis [-0.4, -0.73, 0.56] at 0.38 Hz (peak 0.63 m/s).
# Parked true clearance over 60 s: start 0.264 m, goal -0.013 m; at its appearance, from the arm crossing: -0.020 m.
name: r3_07_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: box
  size: [0.154, 0.128, 0.073]
  appear_time_s: 1.516
  harmonic:
    center: [0.475, -0.303, 0.555]
    axis: [-0.401, -0.727, 0.558]
    amplitude_m: 0.264
    frequency_hz: 0.382
    phase_rad: 5.737
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
