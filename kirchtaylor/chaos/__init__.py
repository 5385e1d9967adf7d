"""Chaos studies of the strobe map (the Lyapunov spectrum; the indicators move here with the
tree's reorganisation)."""
