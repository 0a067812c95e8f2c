"""Tabular Q-learning: the agent, state-action space reduction, training, checkpoints."""
