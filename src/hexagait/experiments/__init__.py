"""Experiments across seeds and configurations: sweeps (local pool, Ray)."""
