"""Simulation: MJCF builder, terrains, the batch evaluator, rendering."""
