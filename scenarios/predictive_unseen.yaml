# Predictive mode on motions written to be unlike the ones it was developed on: the seed
# scene's obstacle turned into other shapes, directions, speeds and frequencies (overrides of
# the seed scenarios). The close sideways box passes 7.5 cm beyond the tool's path and its
# sweep reaches the goal pose itself (in every IK branch; README: it traps an arm parked
# there). Each obstacle keeps the seed scenes' phase and enters at 5 s, so the close box
# and the sphere crossing the path enter in the middle of the crossing path, where the
# arm may be (a contact at 5.0 s is that entry, not a prediction). Measured latency,
# perception 30 Hz / 5 mm / 30 ms.
#   rmini experiment scenarios/predictive_unseen.yaml --duration 90
name: predictive_unseen
iterations: 2
first_seed: 1
workers: 2
random_obstacle_phase: false
rows:
- label: diagonal cylinder 0.2Hz
  scenario: seed_dynamic_50.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - perception.noise_std_m=0.005
  - perception.latency_s=0.03
  - moving_obstacles[0].harmonic.axis=[0.7, 0.7, 0.0]
  - moving_obstacles[0].harmonic.center=[0.95, 0.0, 0.5]
  - moving_obstacles[0].harmonic.amplitude_m=0.5
  - moving_obstacles[0].harmonic.frequency_hz=0.2
  baseline: obstacle-free 0.5v
- label: bobbing sphere 0.5Hz
  scenario: seed_dynamic_50.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - perception.noise_std_m=0.005
  - perception.latency_s=0.03
  - moving_obstacles[0].shape=sphere
  - moving_obstacles[0].size=[0.08]
  - moving_obstacles[0].harmonic.axis=[0.0, 0.0, 1.0]
  - moving_obstacles[0].harmonic.center=[0.62, 0.0, 0.55]
  - moving_obstacles[0].harmonic.amplitude_m=0.3
  - moving_obstacles[0].harmonic.frequency_hz=0.5
  baseline: obstacle-free 0.5v
- label: sideways box 0.15Hz
  scenario: seed_dynamic_50.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - perception.noise_std_m=0.005
  - perception.latency_s=0.03
  - moving_obstacles[0].shape=box
  - moving_obstacles[0].size=[0.15, 0.15, 0.15]
  - moving_obstacles[0].harmonic.axis=[0.0, 1.0, 0.0]
  - moving_obstacles[0].harmonic.center=[0.72, 0.0, 0.45]
  - moving_obstacles[0].harmonic.amplitude_m=0.5
  - moving_obstacles[0].harmonic.frequency_hz=0.15
  baseline: obstacle-free 0.5v
- label: fast cylinder 0.45Hz
  scenario: seed_dynamic_50.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - perception.noise_std_m=0.005
  - perception.latency_s=0.03
  - moving_obstacles[0].harmonic.amplitude_m=0.5
  - moving_obstacles[0].harmonic.frequency_hz=0.45
  baseline: obstacle-free 0.5v
- label: sphere bobbing across the path 0.3Hz
  scenario: seed_dynamic_50.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - perception.noise_std_m=0.005
  - perception.latency_s=0.03
  - moving_obstacles[0].shape=sphere
  - moving_obstacles[0].size=[0.07]
  - moving_obstacles[0].harmonic.axis=[0.0, 0.0, 1.0]
  - moving_obstacles[0].harmonic.center=[0.5, 0.0, 0.45]
  - moving_obstacles[0].harmonic.amplitude_m=0.3
  - moving_obstacles[0].harmonic.frequency_hz=0.3
  baseline: obstacle-free 0.5v
- label: box sweeping sideways close 0.2Hz
  scenario: seed_dynamic_50.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - perception.noise_std_m=0.005
  - perception.latency_s=0.03
  - moving_obstacles[0].shape=box
  - moving_obstacles[0].size=[0.15, 0.15, 0.15]
  - moving_obstacles[0].harmonic.axis=[0.0, 1.0, 0.0]
  - moving_obstacles[0].harmonic.center=[0.6, 0.0, 0.45]
  - moving_obstacles[0].harmonic.amplitude_m=0.55
  - moving_obstacles[0].harmonic.frequency_hz=0.2
  baseline: obstacle-free 0.5v
- label: fast cylinder to x=0.3 0.45Hz
  scenario: seed_dynamic_50.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - perception.noise_std_m=0.005
  - perception.latency_s=0.03
  - moving_obstacles[0].harmonic.center=[0.85, 0.0, 0.5]
  - moving_obstacles[0].harmonic.amplitude_m=0.55
  - moving_obstacles[0].harmonic.frequency_hz=0.45
  baseline: obstacle-free 0.5v
- label: cylinder 0.2Hz at 0.1v
  scenario: seed_dynamic_10.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - perception.noise_std_m=0.005
  - perception.latency_s=0.03
  - moving_obstacles[0].harmonic.frequency_hz=0.2
  baseline: obstacle-free 0.1v
- label: obstacle-free 0.5v
  scenario: seed_dynamic_50.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - moving_obstacles[0].appear_time_s=1000000
- label: obstacle-free 0.1v
  scenario: seed_dynamic_10.yaml
  set:
  - planning.mode=predictive
  - planning.latency=measured
  - moving_obstacles[0].appear_time_s=1000000
