# Drawn at random (tools/random_motions.py, seed 2029): a sphere [0.091] swinging 0.25 m on axis [0.24, 0.02, 0.97] at 0.34 Hz (peak 0.55 m/s).
# Parked true clearance over 60 s: start 0.313 m, goal 0.199 m; at its appearance, from the arm crossing: 0.500 m.
name: r5_09_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.091]
  appear_time_s: 4.041
  harmonic:
    center: [0.783, -0.079, 0.798]
    axis: [0.24, 0.021, 0.971]
    amplitude_m: 0.254
    frequency_hz: 0.342
    phase_rad: 1.936
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
