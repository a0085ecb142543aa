# Drawn at random (tools/random_motions.py, seed 2029): a sphere [0.083] swinging 0.39 m on axis [0.87, -0.29, -0.41] at 0.29 Hz (peak 0.71 m/s).
# Parked true clearance over 60 s: start -0.101 m, goal 0.298 m; at its appearance, from the arm crossing: 0.203 m.
name: r5_05_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.083]
  appear_time_s: 2.215
  harmonic:
    center: [0.64, 0.196, 0.34]
    axis: [0.866, -0.293, -0.406]
    amplitude_m: 0.387
    frequency_hz: 0.294
    phase_rad: 2.582
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
