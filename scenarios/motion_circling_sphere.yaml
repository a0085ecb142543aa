# A sphere (7 cm) circling at 0.31 m/s in the horizontal plane z = 0.5 m round (0.75, 0):
# through the middle of the crossing path and close past both cycle poses (12 straight
# pieces, a 30 degree corner every 0.5 s; period 6 s).
# Written for predictive mode after its development, run first on 41c8224 (README).
name: motion_circling_sphere
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: ball
  shape: sphere
  size: [0.07]
  appear_time_s: 3.0
  waypoints:
    points:
    - [0.45, 0.0, 0.5]
    - [0.49, -0.15, 0.5]
    - [0.6, -0.26, 0.5]
    - [0.75, -0.3, 0.5]
    - [0.9, -0.26, 0.5]
    - [1.01, -0.15, 0.5]
    - [1.05, -0.0, 0.5]
    - [1.01, 0.15, 0.5]
    - [0.9, 0.26, 0.5]
    - [0.75, 0.3, 0.5]
    - [0.6, 0.26, 0.5]
    - [0.49, 0.15, 0.5]
    - [0.45, 0.0, 0.5]
    times_s: [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0]
    loop: true
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
