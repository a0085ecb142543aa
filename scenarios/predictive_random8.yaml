# Predictive mode on ten motions drawn at random after it was developed (each file says what
# moves how; tools/random_motions.py draws them with seed 2032), against an obstacle-free
# baseline (README).
#   rmini experiment scenarios/predictive_random8.yaml --iterations 2 --duration 60
name: predictive_random8
iterations: 2
first_seed: 1
workers: 2
random_obstacle_phase: false
rows:
- {label: 01_harmonic, scenario: r8_01_harmonic.yaml, baseline: obstacle-free}
- {label: 02_waypoints, scenario: r8_02_waypoints.yaml, baseline: obstacle-free}
- {label: 03_harmonic, scenario: r8_03_harmonic.yaml, baseline: obstacle-free}
- {label: 04_waypoints, scenario: r8_04_waypoints.yaml, baseline: obstacle-free}
- {label: 05_harmonic, scenario: r8_05_harmonic.yaml, baseline: obstacle-free}
- {label: 06_waypoints, scenario: r8_06_waypoints.yaml, baseline: obstacle-free}
- {label: 07_harmonic, scenario: r8_07_harmonic.yaml, baseline: obstacle-free}
- {label: 08_waypoints, scenario: r8_08_waypoints.yaml, baseline: obstacle-free}
- {label: 09_harmonic, scenario: r8_09_harmonic.yaml, baseline: obstacle-free}
- {label: 10_waypoints, scenario: r8_10_waypoints.yaml, baseline: obstacle-free}
- label: obstacle-free
  scenario: r8_01_harmonic.yaml
  set: ['moving_obstacles[0].appear_time_s=1000000']
