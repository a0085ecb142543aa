# A cylinder swings sideways (along y) at x = 0.5 m, through both cycle poses: every 10 s it
# passes over the start pose and the goal pose twice (peak 0.38 m/s), so no pose of the cycle
# is safe to park at for long. It is there from t = 0, at the far end of its swing (y = 0.6 m).
# The arm can keep clear only by leaving the slab it sweeps (x 0.4-0.6 m) and visiting the
# poses between its passes. Perception 30 Hz, 5 mm, 30 ms.
name: motion_pose_sweeper
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
  - name: sweeper
    shape: cylinder
    size: [0.1, 1.0]
    appear_time_s: 0.0
    harmonic:
      center: [0.5, 0.0, 0.5]
      axis: [0.0, 1.0, 0.0]
      amplitude_m: 0.6
      frequency_hz: 0.1
      phase_rad: 1.5708
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 120.0
