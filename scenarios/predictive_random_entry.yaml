# A stress test beside predictive_vs_paper: the seed scene's cylinder enters at 5 s at a
# phase drawn from each seed, so it may appear anywhere on its stroke, moving either way at
# up to 2.6 m/s (0.6 Hz), while the arm is mid-crossing. Nothing in the measurements can
# foresee a teleport next to the arm: a contact in the first second after it appears says
# how often the scene makes one unavoidable, not how well the mode predicts; the table's
# time to first collision is counted from the start (entry at 5 s).
#   rmini experiment scenarios/predictive_random_entry.yaml --iterations 5 --duration 60
name: predictive_random_entry
iterations: 10
first_seed: 1
workers: 2
random_obstacle_phase: true
rows:
  - label: predictive 0.5v 0.6Hz, random entry
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.latency_s=0.03]
    baseline: obstacle-free 0.5v
  - label: predictive 0.5v 0.06Hz, random entry
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.latency_s=0.03,
          "moving_obstacles[0].harmonic.frequency_hz=0.06"]
    baseline: obstacle-free 0.5v
  - label: obstacle-free 0.5v
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, "moving_obstacles[0].appear_time_s=1000000"]
