# Drawn at random (tools/random_motions.py, seed 2029): a cylinder [0.058, 0.892] swinging 0.28 m on axis [-0.98, -0.02, -0.2] at 0.79 Hz (peak 1.37 m/s).
# Parked true clearance over 60 s: start -0.052 m, goal 0.174 m; at its appearance, from the arm crossing: 0.011 m.
name: r5_03_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: cylinder
  size: [0.058, 0.892]
  appear_time_s: 2.008
  harmonic:
    center: [0.575, 0.141, 0.358]
    axis: [-0.98, -0.02, -0.199]
    amplitude_m: 0.276
    frequency_hz: 0.794
    phase_rad: 3.375
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
