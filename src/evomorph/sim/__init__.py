"""Simulation: MJCF builder, terrains, the batch evaluator and its episode loop."""
