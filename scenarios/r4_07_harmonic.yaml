# Drawn at random (tools/random_motions.py, seed 2028): a cylinder [0.035, 0.615] swinging 0.44 m on axis [0.27, -0.69, 0.67] at 0.45 Hz (peak 1.25 m/s).
# Parked true clearance over 60 s: start 0.139 m, goal 0.203 m; at its appearance, from the arm crossing: 0.035 m.
name: r4_07_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: obstacle
  shape: cylinder
  size: [0.035, 0.615]
  appear_time_s: 3.797
  harmonic:
    center: [0.686, -0.015, 0.175]
    axis: [0.271, -0.688, 0.673]
    amplitude_m: 0.441
    frequency_hz: 0.45
    phase_rad: 3.448
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
