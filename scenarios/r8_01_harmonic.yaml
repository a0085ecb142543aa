# Drawn at random (tools/random_motions.py, seed 2032): a box [0.082, 0.07, 0.159] swinging 0.26 m on axis [0.03, -0.36, 0.93] at 0.47 Hz (peak 0.78 m/s).
# Parked true clearance over 60 s: start 0.210 m, goal 0.135 m; at its appearance, from the arm crossing: 0.253 m.
name: r8_01_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: box
  size: [0.082, 0.07, 0.159]
  appear_time_s: 3.442
  harmonic:
    center: [0.573, -0.11, 0.571]
    axis: [0.032, -0.359, 0.933]
    amplitude_m: 0.263
    frequency_hz: 0.472
    phase_rad: 2.03
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
