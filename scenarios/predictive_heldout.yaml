# Predictive mode on six motions written after it was developed (each file says what moves
# how), against an obstacle-free baseline; first run on 41c8224, where the dropping sphere
# hit a stopped arm (README).
#   rmini experiment scenarios/predictive_heldout.yaml --iterations 2 --duration 60
name: predictive_heldout
iterations: 2
first_seed: 1
workers: 2
random_obstacle_phase: false
rows:
- label: circling sphere
  scenario: motion_circling_sphere.yaml
  baseline: obstacle-free
- label: fast side lunge
  scenario: motion_side_lunge.yaml
  baseline: obstacle-free
- label: dropping sphere
  scenario: motion_dropping_sphere.yaml
  baseline: obstacle-free
- label: two obstacles
  scenario: motion_two_crossing.yaml
  baseline: obstacle-free
- label: bad sensor
  scenario: motion_bad_sensor.yaml
  baseline: obstacle-free
- label: erratic box
  scenario: motion_erratic_box.yaml
  baseline: obstacle-free
- label: obstacle-free
  scenario: motion_dropping_sphere.yaml
  set:
  - moving_obstacles[0].appear_time_s=1000000
