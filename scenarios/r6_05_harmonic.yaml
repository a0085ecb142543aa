# Drawn at random (tools/random_motions.py, seed 2030): a sphere [0.064] swinging 0.49 m on axis [-0.69, -0.69, 0.24] at 0.21 Hz (peak 0.64 m/s).
# Parked true clearance over 60 s: start 0.324 m, goal 0.154 m; at its appearance, from the arm crossing: 0.303 m.
name: r6_05_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.064]
  appear_time_s: 4.771
  harmonic:
    center: [0.92, 0.145, 0.525]
    axis: [-0.685, -0.688, 0.24]
    amplitude_m: 0.492
    frequency_hz: 0.206
    phase_rad: 6.254
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
