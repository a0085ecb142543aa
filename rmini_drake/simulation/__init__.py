"""The simulation diagram: moving obstacles, the cycle-space planner, the arm station, monitors."""
