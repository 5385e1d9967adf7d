"""Finite rods: boundary-value problems (clamped ends, magnetic tweezers, rings) solved by
multiple shooting on the Kirchhoff equations in the director frame, their stability from
the conjugate points of the Jacobi equation, and their continuation in the end conditions.

Layer: above ``maps`` and ``periodic``, beside ``chaos`` and ``interval``."""

from .ends import Clamped, Ring, Tweezers
from .solve import BVP_STATUSES, Equilibrium, bvp

__all__ = ["BVP_STATUSES", "Clamped", "Equilibrium", "Ring", "Tweezers", "bvp"]
