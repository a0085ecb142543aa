# Drawn at random (tools/random_motions.py, seed 2027): a box [0.091, 0.153, 0.133] swinging 0.36 m on axis [0.12, -0.68, 0.72] at 0.46 Hz (peak 1.05 m/s).
# Parked true clearance over 60 s: start 0.127 m, goal -0.020 m; at its appearance, from the arm crossing: -0.047 m.
name: r3_05_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: box
  size: [0.091, 0.153, 0.133]
  appear_time_s: 3.979
  harmonic:
    center: [0.488, -0.14, 0.438]
    axis: [0.117, -0.682, 0.722]
    amplitude_m: 0.362
    frequency_hz: 0.46
    phase_rad: 3.332
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
