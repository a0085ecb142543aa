# A sphere oscillating sideways at 0.4 Hz with 0.6 m amplitude (up to 1.5 m/s) in front of
# the arm, while a slow cylinder comes and goes along x: two obstacles, one fast.
name: motion_fast_harmonic
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
  - name: ball
    shape: sphere
    size: [0.07]
    appear_time_s: 2.0
    harmonic: {center: [0.75, 0.0, 0.55], axis: [0.0, 1.0, 0.0], amplitude_m: 0.6, frequency_hz: 0.4}
  - name: cylinder
    shape: cylinder
    size: [0.1, 1.0]
    appear_time_s: 6.0
    harmonic: {center: [1.1, 0.0, 0.5], axis: [1.0, 0.0, 0.0], amplitude_m: 0.6, frequency_hz: 0.06}
planning: {mode: predictive, latency: measured}
perception: {rate_hz: 30.0, noise_std_m: 0.005, latency_s: 0.03}
speed_scaling: 0.5
duration_s: 120.0
