"""kirchtaylor: static shapes of nonhomogeneous Kirchhoff rods with heyoka's Taylor integrator.

The public surface; the stages below it, each importing only from the ones before:

* ``model``: rod parameters, stiffness profiles, the rod, Hamilton's equations;
* ``homogeneous``: the mpmath closed forms of the homogeneous rod (public, stands apart);
* ``engine``: heyoka plumbing only (number types, the compile cache, the one chunk runner,
  the shared options);
* ``results``: the result convention (status vocabularies, typed provenance);
* the verbs ``_orbit`` (geometry along the rod in ``_geometry``), ``_strobe``,
  ``_periodic``, ``_continuation``, ``_chaos``, ``_sweep``, and ``_runs`` (long runs
  streamed to ``io.runfile``);
* presentation: ``_plot`` (every figure, rods as tubes included),
  ``_export`` (orbit and map files), ``_viewer`` (the report's 3D view), ``_appendix``,
  ``_reproduce`` (the main job) and the command line ``cli``.
"""

from . import homogeneous
from ._appendix import PAPER_COEFFICIENTS, appendix_report, appendix_rows
from ._certify import WRAPPING_METHODS, Certificate, StrobeEnclosure, certify, enclose_strobe
from ._chaos import (
    ChaosIndicators,
    IndicatorMap,
    chaotic_fraction,
    default_threshold,
    fli,
    indicator_map,
    indicators,
    lyapunov,
)
from ._chart import Chart, axis_roots, chart
from ._checks import BadTypeError
from ._continuation import Bifurcation, Branch, continuation, period_doubling_branch
from ._loci import (
    LOCUS_KINDS,
    PARAMETERS,
    Codim2,
    Locus,
    ParameterBranch,
    locus,
    resonance_points,
)
from ._orbit import Orbit, orbit
from ._periodic import FixedPoints, PeriodicOrbit, classify, find_fixed_points, fixed_point
from ._plot import plot_rod
from ._runs import (
    CorruptRunFile,
    RunSummary,
    RunWriteError,
    load_indicators,
    load_map,
    load_strobe,
    read_info,
    resume_run,
    run_indicators,
    run_strobe,
)
from ._strobe import MapJacobian, StrobeMap, map_jacobian, strobe
from ._sweep import InlineExecutor, SweepCell, SweepResult, run_cell, sweep
from .engine.options import Options
from .model.params import PAPER_THETA0, RodParameters, helix_force
from .model.profiles import CosineModulus, FourierModulus
from .model.rod import READINGS, Rod
from .results import BRANCH_STATUSES, NEWTON_STATUSES, ORBIT_STATUSES, Provenance

__version__ = "0.2.0"

__all__ = [
    "FixedPoints",
    "BRANCH_STATUSES",
    "LOCUS_KINDS",
    "PARAMETERS",
    "PAPER_COEFFICIENTS",
    "PAPER_THETA0",
    "InlineExecutor",
    "SweepCell",
    "appendix_report",
    "appendix_rows",
    "default_threshold",
    "run_cell",
    "WRAPPING_METHODS",
    "NEWTON_STATUSES",
    "ORBIT_STATUSES",
    "READINGS",
    "BadTypeError",
    "Bifurcation",
    "Branch",
    "Chart",
    "Codim2",
    "Locus",
    "ParameterBranch",
    "axis_roots",
    "chart",
    "locus",
    "resonance_points",
    "Certificate",
    "ChaosIndicators",
    "CosineModulus",
    "FourierModulus",
    "IndicatorMap",
    "MapJacobian",
    "Options",
    "Orbit",
    "PeriodicOrbit",
    "Provenance",
    "Rod",
    "RodParameters",
    "CorruptRunFile",
    "RunSummary",
    "RunWriteError",
    "StrobeEnclosure",
    "StrobeMap",
    "SweepResult",
    "certify",
    "chaotic_fraction",
    "classify",
    "continuation",
    "enclose_strobe",
    "find_fixed_points",
    "fixed_point",
    "fli",
    "helix_force",
    "homogeneous",
    "indicator_map",
    "indicators",
    "load_indicators",
    "load_map",
    "load_strobe",
    "lyapunov",
    "map_jacobian",
    "orbit",
    "period_doubling_branch",
    "plot_rod",
    "read_info",
    "resume_run",
    "run_indicators",
    "run_strobe",
    "strobe",
    "sweep",
]
