"""Robot bodies: module catalogue, body trees on the grid, JSON, descriptors, drawings."""
