"""From the simulator to a real robot: servo calibration, trajectories, export, replay."""
