# The paper's moving-obstacle experiment in both modes: paper (snapshot at leg start, the
# paper's Algorithm 3) against predictive (sensor -> estimator -> space-time legs, re-checked
# at 50 Hz), at 50 % and 10 % speed, with the cylinder at 0.6 Hz (Δt read in ms: the
# literal reading) and at 0.06 Hz (the reading whose paper-mode results look like Table 5,
# README "Table 5 fidelity"), each speed with an obstacle-free baseline (the cylinder never
# appears) for the legs/min ratio. Measured latency; perception 30 Hz, 5 mm, 30 ms.
# The cylinder keeps the seed scenes' own phase (it enters at 5 s at x = 1.0 moving away
# from the arm); the seeds vary the planner and the sensor noise. With a phase drawn per
# seed (random_obstacle_phase: true) it can appear next to an arm mid-crossing at up to
# 2.6 m/s, which no mode that knows obstacles only by measurement can foresee; the README
# gives those figures separately.
#   rmini experiment scenarios/predictive_vs_paper.yaml            # 10 seeds x 5 minutes
#   rmini experiment scenarios/predictive_vs_paper.yaml --iterations 2 --duration 90   # a quick look
name: predictive_vs_paper
iterations: 10
first_seed: 1
workers: 2
random_obstacle_phase: false
rows:
  - label: paper 0.5v 0.6Hz
    scenario: seed_dynamic_50.yaml
    set: [planning.latency=measured]
  - label: predictive 0.5v 0.6Hz
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.latency_s=0.03]
    baseline: obstacle-free 0.5v
  - label: paper 0.5v 0.06Hz
    scenario: seed_dynamic_50.yaml
    set: [planning.latency=measured, "moving_obstacles[0].harmonic.frequency_hz=0.06"]
  - label: predictive 0.5v 0.06Hz
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.latency_s=0.03,
          "moving_obstacles[0].harmonic.frequency_hz=0.06"]
    baseline: obstacle-free 0.5v
  - label: obstacle-free 0.5v
    scenario: seed_dynamic_50.yaml
    set: [planning.mode=predictive, planning.latency=measured, "moving_obstacles[0].appear_time_s=1000000"]
  - label: paper 0.1v 0.6Hz
    scenario: seed_dynamic_10.yaml
    set: [planning.latency=measured]
  - label: predictive 0.1v 0.6Hz
    scenario: seed_dynamic_10.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.latency_s=0.03]
    baseline: obstacle-free 0.1v
  - label: paper 0.1v 0.06Hz
    scenario: seed_dynamic_10.yaml
    set: [planning.latency=measured, "moving_obstacles[0].harmonic.frequency_hz=0.06"]
  - label: predictive 0.1v 0.06Hz
    scenario: seed_dynamic_10.yaml
    set: [planning.mode=predictive, planning.latency=measured, perception.noise_std_m=0.005, perception.latency_s=0.03,
          "moving_obstacles[0].harmonic.frequency_hz=0.06"]
    baseline: obstacle-free 0.1v
  - label: obstacle-free 0.1v
    scenario: seed_dynamic_10.yaml
    set: [planning.mode=predictive, planning.latency=measured, "moving_obstacles[0].appear_time_s=1000000"]
