"""Robot bodies: module catalogue, body trees on the grid, JSON files, geometry, descriptors."""
