# A box lunging toward the arm at 1.5 m/s, stopping 5 cm short of the direct crossing's
# path for two seconds, then backing off; the lunge comes at irregular intervals (not a
# harmonic). Perception 30 Hz, 5 mm noise, 30 ms late.
name: motion_lunge
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
  - name: box
    shape: box
    size: [0.15, 0.15, 0.15]
    appear_time_s: 4.0
    waypoints:
      points: [[1.30, 0.0, 0.45], [1.30, 0.0, 0.45], [0.70, 0.0, 0.45], [0.70, 0.0, 0.45], [1.30, 0.0, 0.45],
               [1.30, 0.0, 0.45], [0.70, 0.05, 0.5], [0.70, 0.05, 0.5], [1.30, 0.0, 0.45]]
      times_s: [0.0, 2.5, 2.9, 4.9, 5.7, 9.0, 9.4, 11.4, 12.2]
      loop: true
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 120.0
