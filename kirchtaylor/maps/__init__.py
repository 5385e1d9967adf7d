"""The maps along the rod: orbits, strobe maps, geometry."""
