# Drawn at random (tools/random_motions.py, seed 2030): a sphere [0.061] swinging 0.33 m on axis [-0.98, 0.2, -0.02] at 0.51 Hz (peak 1.07 m/s).
# Parked true clearance over 60 s: start -0.028 m, goal 0.283 m; at its appearance, from the arm crossing: 0.188 m.
name: r6_07_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.061]
  appear_time_s: 2.354
  harmonic:
    center: [0.48, 0.251, 0.484]
    axis: [-0.979, 0.202, -0.018]
    amplitude_m: 0.333
    frequency_hz: 0.51
    phase_rad: 4.702
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
