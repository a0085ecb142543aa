# Two moving obstacles: the paper's oscillating cylinder, plus a sphere (a swinging
# hand, say) that sweeps across above the wrist's path on a looping waypoint track.
name: two_moving_obstacles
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
  - name: sphere
    shape: sphere
    size: [0.08]
    appear_time_s: 2.0
    waypoints:
      points: [[0.55, 0.6, 0.75], [0.55, -0.6, 0.75], [0.55, 0.6, 0.75]]
      times_s: [0.0, 3.0, 6.0]
      loop: true
planner:
  name: RRT
  time_limit_s: 10.0
planning:
  mode: paper
  latency: fixed
  fixed_latency_s: 0.1
speed_scaling: 0.5
duration_s: 60.0
stop_on_first_collision: true
