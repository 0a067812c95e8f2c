"""The robot: geometry, kinematics, foot targets, tables and the MuJoCo model."""
