# Predictive mode on motions nobody tuned it to (each scenario file says what moves how),
# plus the paper's two-obstacle scene, against an obstacle-free baseline.
#   rmini experiment scenarios/predictive_motions.yaml --iterations 3 --duration 120
name: predictive_motions
iterations: 5
first_seed: 1
workers: 2
random_obstacle_phase: false
rows:
  - label: sideways sphere
    scenario: motion_sideways_sphere.yaml
    baseline: obstacle-free
  - label: lunging box
    scenario: motion_lunge.yaml
    baseline: obstacle-free
  - label: stops in the path
    scenario: motion_stop_in_path.yaml
    baseline: obstacle-free
  - label: fast ball + cylinder
    scenario: motion_fast_harmonic.yaml
    baseline: obstacle-free
  - label: noisy, late, dropped
    scenario: motion_noisy_late.yaml
    baseline: obstacle-free
  - label: wandering ball (never repeats)
    scenario: motion_wandering.yaml
    baseline: obstacle-free
  - label: two obstacles (paper scene)
    scenario: two_moving_obstacles.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.latency_s=0.03]
    baseline: obstacle-free
  - label: obstacle-free
    scenario: motion_sideways_sphere.yaml
    set: ["moving_obstacles[0].appear_time_s=1000000"]
