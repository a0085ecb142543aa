# Predictive mode on ten motions drawn at random after it was developed (each file says what
# moves how; tools/random_motions.py draws them with seed 2033), against an obstacle-free
# baseline (README).
#   rmini experiment scenarios/predictive_random9.yaml --iterations 2 --duration 60
name: predictive_random9
iterations: 2
first_seed: 1
workers: 2
random_obstacle_phase: false
rows:
- {label: 01_mixed, scenario: r9_01_mixed.yaml, baseline: obstacle-free}
- {label: 02_mixed, scenario: r9_02_mixed.yaml, baseline: obstacle-free}
- {label: 03_mixed, scenario: r9_03_mixed.yaml, baseline: obstacle-free}
- {label: 04_mixed, scenario: r9_04_mixed.yaml, baseline: obstacle-free}
- {label: 05_mixed, scenario: r9_05_mixed.yaml, baseline: obstacle-free}
- {label: 06_mixed, scenario: r9_06_mixed.yaml, baseline: obstacle-free}
- {label: 07_mixed, scenario: r9_07_mixed.yaml, baseline: obstacle-free}
- {label: 08_mixed, scenario: r9_08_mixed.yaml, baseline: obstacle-free}
- {label: 09_mixed, scenario: r9_09_mixed.yaml, baseline: obstacle-free}
- {label: 10_mixed, scenario: r9_10_mixed.yaml, baseline: obstacle-free}
- label: obstacle-free
  scenario: r9_01_mixed.yaml
  set: ['moving_obstacles[0].appear_time_s=1000000', 'moving_obstacles[1].appear_time_s=1000000']
