# Drawn at random (tools/random_motions.py, seed 2028): a sphere [0.07] swinging 0.23 m on axis [0.68, -0.7, 0.22] at 0.66 Hz (peak 0.94 m/s).
# Parked true clearance over 60 s: start 0.110 m, goal 0.384 m; at its appearance, from the arm crossing: 0.177 m.
name: r4_05_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.07]
  appear_time_s: 5.007
  harmonic:
    center: [0.689, 0.105, 0.667]
    axis: [0.679, -0.701, 0.219]
    amplitude_m: 0.226
    frequency_hz: 0.664
    phase_rad: 6.202
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
