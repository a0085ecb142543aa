"""Numbers taken from the seed paper (shared/seed/r_mini_paper.md), as read in docs/DESIGN.md §2."""

# Eq. 4.1, c_pose = [qx, qy, qz, qw, x, y, z]; the quaternion is normalised on use.
EQ41_INITIAL_POSE = (0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42)
EQ41_GOAL_POSE = (0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43)

# §4.1 benchmark box: size and pose (identity rotation).
BENCHMARK_BOX_SIZE = (0.5, 0.05, 0.575)
BENCHMARK_BOX_POSE = (0.0, 0.0, 0.0, 1.0, 0.45, 0.0, 0.2874)

# Fig. 5 mean planning times (MoveIt/OMPL), seconds.
FIG5_MEAN_PLANNING_TIME_S = {"RRT": 0.031, "PRM": 0.035}

# Table 5: time to first collision (s) per iteration; None = no collision in 5 minutes.
TABLE5_ROWS = {
    "simulation 0.5v (a)": [64, None, None, 133, 18],
    "hardware 0.1v (a)": [205, 16, 17, 134, 13],
    "simulation 0.5v (b)": [13, 23, 11, 9, 13],
    "hardware 0.1v (b)": [17, 4, 15, 7, 10],
}
TABLE5_COLLIDED = 18
TABLE5_RUNS = 20
TABLE5_MEAN_TIME_TO_COLLISION_S = 40.0
