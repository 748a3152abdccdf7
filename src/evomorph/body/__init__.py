"""Robot bodies: the module catalogue, body trees on the integer grid, JSON, descriptors, drawings."""
