"""Motion planning for r_mini: the collision world, OMPL planners, the task-space RRT."""
