"""Steering: walking a command closed loop, following paths, and the gait library."""
