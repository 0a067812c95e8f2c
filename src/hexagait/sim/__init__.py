"""Simulation on the MuJoCo model."""
