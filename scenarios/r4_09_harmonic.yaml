# Drawn at random (tools/random_motions.py, seed 2028): a sphere [0.055] swinging 0.56 m on axis [0.66, -0.34, 0.67] at 0.26 Hz (peak 0.92 m/s).
# Parked true clearance over 60 s: start 0.170 m, goal 0.110 m; at its appearance, from the arm crossing: 0.226 m.
name: r4_09_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.055]
  appear_time_s: 5.872
  harmonic:
    center: [0.665, -0.158, 0.435]
    axis: [0.662, -0.336, 0.67]
    amplitude_m: 0.562
    frequency_hz: 0.261
    phase_rad: 4.093
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
