"""Scenario files: typed schema, loading with located errors, validation."""
