# Drawn at random (tools/random_motions.py, seed 2030): a sphere [0.088] swinging 0.48 m on axis [-0.18, 0.93, -0.31] at 0.44 Hz (peak 1.32 m/s).
# Parked true clearance over 60 s: start 0.133 m, goal 0.157 m; at its appearance, from the arm crossing: 0.127 m.
name: r6_01_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.088]
  appear_time_s: 4.737
  harmonic:
    center: [0.758, -0.156, 0.401]
    axis: [-0.181, 0.935, -0.305]
    amplitude_m: 0.481
    frequency_hz: 0.437
    phase_rad: 1.752
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
