"""The project's Drake LeafSystems, one module each.

moving_obstacle (MovingObstacle), cycle_space_planner (CycleSpacePlanner),
command_follower (CommandFollower), collision_monitor (CollisionMonitor),
status_watchdog (StatusWatchdog), command_encoder (CommandEncoder). Each docstring lists
the system's ports in Drake's `.. pydrake_system::` form; each has a unit test under
tests/systems/ that drives it directly (`dut`, `FixValue`).
"""
