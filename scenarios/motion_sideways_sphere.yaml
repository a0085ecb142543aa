# Predictive mode against a motion it was not tuned to: a sphere (a hand, say) sweeping
# sideways across the front of the arm at up to 1.1 m/s, 15 cm beyond the tool's path,
# on a looping track (not a harmonic). Perception 30 Hz, 5 mm noise, 30 ms late.
name: motion_sideways_sphere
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
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 120.0
