"""Recovering from damage: a robot that loses a leg walks again within minutes."""
