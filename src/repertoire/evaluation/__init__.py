"""Metrics and pictures of runs: goal reached, collisions, path length, clearance, plots."""
