# A box (12 cm) coming down into the middle of the crossing path and staying there 5-9 s, then away 3-8 s.
# Written for predictive mode after its development (tools/heldout2_motions.py).
name: h2_parked_in_path
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: box
  shape: box
  size: [0.12, 0.12, 0.12]
  appear_time_s: 1.0
  waypoints:
    points:
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 1.4]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 0.47]
    - [0.62, 0.0, 1.4]
    times_s: [0.0, 4.308, 6.208, 14.011, 15.911, 20.051, 21.951, 28.923, 30.823, 36.723, 38.623, 44.379, 46.279, 52.935, 54.835,
      62.029, 63.929, 70.036, 71.936, 78.425, 80.325]
    loop: false
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
