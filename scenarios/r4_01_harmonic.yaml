# Drawn at random (tools/random_motions.py, seed 2028): a box [0.119, 0.134, 0.158] swinging 0.21 m on axis [0.9, 0.11, 0.43] at 1.06 Hz (peak 1.37 m/s).
# Parked true clearance over 60 s: start 0.237 m, goal 0.116 m; at its appearance, from the arm crossing: 0.088 m.
name: r4_01_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: box
  size: [0.119, 0.134, 0.158]
  appear_time_s: 3.972
  harmonic:
    center: [0.703, -0.066, 0.695]
    axis: [0.897, 0.114, 0.428]
    amplitude_m: 0.206
    frequency_hz: 1.058
    phase_rad: 4.029
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
