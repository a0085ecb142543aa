# Drawn at random (tools/random_motions.py, seed 2028): a box [0.127, 0.129, 0.092] swinging 0.33 m on axis [-0.52, 0.85, 0.03] at 0.41 Hz (peak 0.86 m/s).
# Parked true clearance over 60 s: start -0.036 m, goal 0.141 m; at its appearance, from the arm crossing: -0.063 m.
name: r4_03_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: box
  size: [0.127, 0.129, 0.092]
  appear_time_s: 1.229
  harmonic:
    center: [0.686, -0.084, 0.406]
    axis: [-0.521, 0.853, 0.035]
    amplitude_m: 0.332
    frequency_hz: 0.412
    phase_rad: 2.275
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
