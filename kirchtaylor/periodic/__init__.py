"""Periodic orbits: fixed points, branches, loci, the resonance chart."""
