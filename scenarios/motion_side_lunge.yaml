# A box (12 cm) lunging sideways at 1.4 m/s from y = -1.3 m to y = -0.52 m, beside the goal
# pose, holding there 1.45 s, backing off; every 5 s.
# Written for predictive mode after its development, run first on 41c8224 (README).
name: motion_side_lunge
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: box
  shape: box
  size: [0.12, 0.12, 0.12]
  appear_time_s: 2.0
  waypoints:
    points:
    - [0.55, -1.3, 0.45]
    - [0.55, -1.3, 0.45]
    - [0.55, -0.52, 0.45]
    - [0.55, -0.52, 0.45]
    - [0.55, -1.3, 0.45]
    times_s: [0.0, 2.0, 2.55, 4.0, 5.0]
    loop: true
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
