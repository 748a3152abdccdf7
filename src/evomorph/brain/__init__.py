"""Robot brains: the differential CPG network and its trajectory."""
