# Drawn at random (tools/random_motions.py, seed 2027): a sphere [0.042] swinging 0.45 m on axis [-0.76, 0.64, -0.11] at 0.45 Hz (peak 1.28 m/s).
# Parked true clearance over 60 s: start 0.158 m, goal 0.019 m; at its appearance, from the arm crossing: 0.010 m.
name: r3_03_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: sphere
  size: [0.042]
  appear_time_s: 3.712
  harmonic:
    center: [0.644, -0.334, 0.371]
    axis: [-0.762, 0.638, -0.106]
    amplitude_m: 0.451
    frequency_hz: 0.453
    phase_rad: 2.898
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
