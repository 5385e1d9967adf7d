"""kirchtaylor: static shapes of nonhomogeneous Kirchhoff rods with heyoka's Taylor integrator.

The public surface; everything else lives in private modules, one per stage:
``_params`` -> ``_profiles`` -> ``homogeneous`` (mpmath closed forms) -> ``_rod`` ->
``_system`` (heyoka expressions, compiled-integrator cache) -> verbs (``_orbit``,
``_strobe``, ...) -> the command line (``cli``).
"""

from . import homogeneous
from ._orbit import Orbit, orbit
from ._params import RodParameters, helix_force
from ._profiles import CosineModulus, FourierModulus
from ._rod import READINGS, Rod
from ._strobe import StrobeMap, map_jacobian, strobe

__version__ = "0.1.0"

__all__ = [
    "READINGS",
    "CosineModulus",
    "FourierModulus",
    "Orbit",
    "Rod",
    "RodParameters",
    "StrobeMap",
    "helix_force",
    "homogeneous",
    "map_jacobian",
    "orbit",
    "strobe",
]
