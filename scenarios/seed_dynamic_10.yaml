# The paper's moving-obstacle experiment (§4.2, Table 5) at 10 % of the maximum velocity.
# The arm shuttles between the eq. 4.1 poses; each leg is planned with RRT on a snapshot
# of the scene taken when the leg starts (paper mode: nothing is re-checked during a leg).
# A cylinder (radius 0.1 m, height 1 m) standing on the floor in front of the robot
# oscillates along x: x(t) = 1 + 0.7 sin(2 pi 0.6 t), i.e. between 0.3 and 1.7 m
# (the paper's 0.0006 with t in milliseconds), and enters the scene 5 s after the start.
# The evidence favours the other reading, 0.06 Hz (rmini sweep scenarios/table5_fidelity.yaml,
# 160 paper-mode runs, README "Table 5 fidelity"): at 0.06 Hz the times to first collision
# match the paper's 20 (median 13.0 s vs 16 s, two-sample KS 0.26, p 0.21) and collide by
# the paper's mechanism (a leg planned on an outdated snapshot); at 0.6 Hz every run hits
# the cylinder 0.2-0.9 s after it enters (median 5.6 s from the start, KS 0.84). 0.6 Hz stays
# here as the tests' and figures' baseline; for the favoured reading run with
#   --set moving_obstacles[0].harmonic.frequency_hz=0.06
name: seed_dynamic_10
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
  - name: cylinder
    shape: cylinder
    size: [0.1, 1.0]
    appear_time_s: 5.0
    harmonic:
      center: [1.0, 0.0, 0.5]
      axis: [1.0, 0.0, 0.0]
      amplitude_m: 0.7
      frequency_hz: 0.6
      phase_rad: 0.0
planner:
  name: RRT
  time_limit_s: 10.0
  seed: 0
planning:
  mode: paper
  # A fixed latency keeps runs deterministic; `measured` charges the real wall time.
  latency: fixed
  fixed_latency_s: 0.1
speed_scaling: 0.1
duration_s: 300.0
stop_on_first_collision: true
