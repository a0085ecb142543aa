# The paper's planner benchmark (§4.1, Fig. 5): 50 queries from the eq. 4.1 initial pose
# to the goal pose past a thin wall, 10 s limit each, default planner settings.
name: seed_benchmark
description: >
  Box 0.5 x 0.05 x 0.575 m at (0.45, 0, 0.2874), identity rotation, a thin wall between
  the two eq. 4.1 poses. Poses are [qx, qy, qz, qw, x, y, z] (quaternion x-y-z-w,
  normalised on load). The initial pose is solved from the `home` configuration; a pose
  goal becomes the collision-free IK solution nearest the initial joints.
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
static_obstacles:
  - name: benchmark_box
    shape: box
    size: [0.5, 0.05, 0.575]
    pose: [0.0, 0.0, 0.0, 1.0, 0.45, 0.0, 0.2874]
planner:
  name: RRTConnect
  time_limit_s: 10.0
  seed: 0
  simplify: true
  margin_m: 0.025
