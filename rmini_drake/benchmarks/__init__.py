"""Benchmarks: commands that print figures and write them to a file (never timed tests)."""
