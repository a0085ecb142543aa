# Drawn at random (tools/random_motions.py, seed 2032): a sphere [0.056] swinging 0.47 m on axis [0.25, -0.6, -0.76] at 0.29 Hz (peak 0.86 m/s).
# Parked true clearance over 60 s: start 0.324 m, goal 0.001 m; at its appearance, from the arm crossing: 0.091 m.
name: r8_09_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.056]
  appear_time_s: 3.551
  harmonic:
    center: [0.585, -0.263, 0.455]
    axis: [0.249, -0.603, -0.758]
    amplitude_m: 0.468
    frequency_hz: 0.292
    phase_rad: 5.848
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
