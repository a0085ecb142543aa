# A cylinder walks in at 0.5 m/s and stops in the middle of the arm's direct crossing for
# good (no loop): the arm has to find another way round. Perception 30 Hz, 5 mm, 30 ms.
name: motion_stop_in_path
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
  - name: post
    shape: cylinder
    size: [0.06, 1.0]
    appear_time_s: 3.0
    waypoints:
      points: [[1.4, 0.0, 0.5], [0.62, 0.0, 0.5], [0.62, 0.0, 0.5]]
      times_s: [0.0, 1.56, 2.0]
      loop: false
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 120.0
