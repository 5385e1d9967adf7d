"""Interval-arithmetic proofs of periodic orbits."""
