"""Benchmarks of the project (scripts, never timed tests): ``python -m benchmarks``."""
