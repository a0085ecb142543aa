# Predictive mode on eight more motions written after it was developed (each file says what
# moves how; tools/heldout2_motions.py writes them), against an obstacle-free baseline (README).
#   rmini experiment scenarios/predictive_heldout2.yaml --iterations 2 --duration 60
name: predictive_heldout2
iterations: 2
first_seed: 1
workers: 2
random_obstacle_phase: false
rows:
- {label: lunge_at_start, scenario: h2_lunge_at_start.yaml, baseline: obstacle-free}
- {label: parked_in_path, scenario: h2_parked_in_path.yaml, baseline: obstacle-free}
- {label: fast_dash, scenario: h2_fast_dash.yaml, baseline: obstacle-free}
- {label: tilted_swing, scenario: h2_tilted_swing.yaml, baseline: obstacle-free}
- {label: three_spheres, scenario: h2_three_spheres.yaml, baseline: obstacle-free}
- {label: random_fast, scenario: h2_random_fast.yaml, baseline: obstacle-free}
- {label: goal_squatter, scenario: h2_goal_squatter.yaml, baseline: obstacle-free}
- {label: blurred_sideways, scenario: h2_blurred_sideways.yaml, baseline: obstacle-free}
- label: obstacle-free
  scenario: h2_tilted_swing.yaml
  set: ['moving_obstacles[0].appear_time_s=1000000']
