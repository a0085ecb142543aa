# The sideways sphere again, seen badly: 1 cm noise, 100 ms late, a fifth of the
# measurements lost, at 20 Hz.
name: motion_noisy_late
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
  - name: hand
    shape: sphere
    size: [0.08]
    appear_time_s: 3.0
    waypoints:
      points: [[0.68, 0.75, 0.45], [0.68, -0.75, 0.45], [0.68, -0.75, 0.45], [0.68, 0.75, 0.45]]
      times_s: [0.0, 1.4, 2.4, 3.8]
      loop: true
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 20.0, noise_std_m: 0.01, latency_s: 0.1, dropout: 0.2}
speed_scaling: 0.5
duration_s: 120.0
