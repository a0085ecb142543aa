# A box (10 cm) drifting at 0.15 m/s onto the goal pose's tool position, sitting there 3-6 s, drifting off.
# Written for predictive mode after its development (tools/heldout2_motions.py).
name: h2_goal_squatter
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
- name: box
  shape: box
  size: [0.1, 0.1, 0.1]
  appear_time_s: 1.0
  waypoints:
    points:
    - [0.9, -0.6, 0.43]
    - [0.9, -0.6, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.9, -0.6, 0.43]
    - [0.9, -0.6, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.9, -0.6, 0.43]
    - [0.9, -0.6, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.9, -0.6, 0.43]
    - [0.9, -0.6, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.9, -0.6, 0.43]
    - [0.9, -0.6, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.46, -0.29, 0.43]
    - [0.9, -0.6, 0.43]
    times_s: [0.0, 2.655, 6.244, 11.857, 15.445, 18.511, 22.1, 27.782, 31.37, 34.594, 38.183, 41.354, 44.943, 48.103, 51.691,
      55.845, 59.433, 61.848, 65.436, 69.725, 73.314]
    loop: false
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 60.0
