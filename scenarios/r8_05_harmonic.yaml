# Drawn at random (tools/random_motions.py, seed 2032): a cylinder [0.038, 0.463] swinging 0.51 m on axis [0.37, 0.27, 0.89] at 0.12 Hz (peak 0.38 m/s).
# Parked true clearance over 60 s: start 0.412 m, goal -0.051 m; at its appearance, from the arm crossing: 0.500 m.
name: r8_05_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: cylinder
  size: [0.038, 0.463]
  appear_time_s: 2.552
  harmonic:
    center: [0.667, -0.16, 0.858]
    axis: [0.369, 0.274, 0.888]
    amplitude_m: 0.505
    frequency_hz: 0.12
    phase_rad: 1.043
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
