# Predictive mode on the demo scene (seed_dynamic_50, the literal 0.6 Hz cylinder) with
# perception far worse than the demo's 30 Hz / 5 mm / 30 ms, and a cylinder that sweeps
# through both cycle poses. Each row should end with no contact; legs/min falls as the
# sensor gets worse. No row was tuned for.
#   rmini experiment scenarios/predictive_extreme_perception.yaml --iterations 2 --duration 60
name: predictive_extreme_perception
iterations: 2
first_seed: 1
workers: 2
duration_s: 60.0
random_obstacle_phase: false
rows:
  - label: demo perception (30 Hz, 5 mm, 30 ms)
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.latency_s=0.03]
    baseline: obstacle-free
  - label: 5 Hz, 2 cm, 150 ms, half lost
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.rate_hz=5, perception.noise_std_m=0.02, perception.latency_s=0.15, perception.dropout=0.5]
    baseline: obstacle-free
  - label: 95 % of measurements lost
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.dropout=0.95]
    baseline: obstacle-free
  - label: 300 ms late
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.latency_s=0.3]
    baseline: obstacle-free
  - label: 500 Hz
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.rate_hz=500, perception.noise_std_m=0.005, perception.latency_s=0.03]
    baseline: obstacle-free
  - label: sweeps through both poses (0.1 Hz)
    scenario: motion_pose_sweeper.yaml
    baseline: obstacle-free
  - label: obstacle-free
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, "moving_obstacles[0].appear_time_s=1000000"]
