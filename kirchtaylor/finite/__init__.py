"""Finite rods: boundary-value problems (clamped ends, magnetic tweezers, rings) solved by
multiple shooting on the Kirchhoff equations in the director frame, their stability from
the conjugate points of the Jacobi equation, and their continuation in the end conditions.

Layer: above ``maps`` and ``periodic``, beside ``chaos`` and ``interval``."""

from . import figures
from .branch import BVP_PARAMETERS, BvpBranch, SpecialPoint, bvp_continuation, switch_branch
from .ends import Clamped, Ring, Tweezers
from .solve import BVP_STATUSES, Equilibrium, bvp

__all__ = ["BVP_PARAMETERS", "BVP_STATUSES", "BvpBranch", "Clamped", "Equilibrium", "Ring",
           "SpecialPoint", "Tweezers", "bvp", "bvp_continuation", "figures", "switch_branch"]
