"""kirchtaylor: static shapes of nonhomogeneous Kirchhoff rods with heyoka's Taylor integrator.

The public surface; everything else lives in private modules, one per stage:
``_params`` -> ``_profiles`` -> ``homogeneous`` (mpmath closed forms) -> ``_rod`` ->
``_system`` (heyoka expressions, compiled-integrator cache) -> verbs (``_orbit``,
``_strobe``, ``_periodic``, ``_continuation``, ...) -> the main job (``_reproduce``) and the
command line (``cli``).
"""

from . import homogeneous
from ._chaos import (
    ChaosIndicators,
    IndicatorMap,
    chaotic_fraction,
    fli,
    indicator_map,
    indicators,
    lyapunov,
)
from ._continuation import Bifurcation, Branch, continuation, period_doubling_branch
from ._orbit import Orbit, orbit
from ._params import RodParameters, helix_force
from ._periodic import PeriodicOrbit, classify, find_fixed_points, fixed_point
from ._profiles import CosineModulus, FourierModulus
from ._rod import READINGS, Rod
from ._store import (
    RunSummary,
    load_indicators,
    load_map,
    load_strobe,
    read_info,
    resume_run,
    run_indicators,
    run_strobe,
)
from ._strobe import StrobeMap, map_jacobian, strobe
from ._sweep import SweepResult, sweep

__version__ = "0.1.0"

__all__ = [
    "READINGS",
    "Bifurcation",
    "Branch",
    "ChaosIndicators",
    "IndicatorMap",
    "RunSummary",
    "SweepResult",
    "chaotic_fraction",
    "fli",
    "indicator_map",
    "indicators",
    "load_indicators",
    "load_map",
    "load_strobe",
    "lyapunov",
    "read_info",
    "resume_run",
    "run_indicators",
    "run_strobe",
    "sweep",
    "CosineModulus",
    "FourierModulus",
    "Orbit",
    "PeriodicOrbit",
    "Rod",
    "RodParameters",
    "StrobeMap",
    "classify",
    "continuation",
    "find_fixed_points",
    "fixed_point",
    "helix_force",
    "homogeneous",
    "map_jacobian",
    "orbit",
    "period_doubling_branch",
    "strobe",
]
