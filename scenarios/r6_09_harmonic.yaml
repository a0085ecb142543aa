# Drawn at random (tools/random_motions.py, seed 2030): a cylinder [0.034, 0.304] swinging 0.36 m on axis [0.65, -0.29, 0.71] at 0.61 Hz (peak 1.39 m/s).
# Parked true clearance over 60 s: start 0.043 m, goal 0.001 m; at its appearance, from the arm crossing: -0.060 m.
name: r6_09_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: cylinder
  size: [0.034, 0.304]
  appear_time_s: 2.538
  harmonic:
    center: [0.426, -0.131, 0.601]
    axis: [0.646, -0.289, 0.707]
    amplitude_m: 0.363
    frequency_hz: 0.608
    phase_rad: 4.949
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
