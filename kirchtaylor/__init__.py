"""kirchtaylor: static shapes of nonhomogeneous Kirchhoff rods with heyoka's Taylor integrator.

The public surface. The stages below it, lowest first; each imports only from its own
stage or lower ones (checked in CI by import-linter's layers contract in pyproject.toml):

* ``model``: rod parameters, stiffness profiles (from coefficients, samples or a DNA
  sequence and its step table), physical units, the rod, Hamilton's equations;
* ``homogeneous``: the mpmath closed forms of the homogeneous rod (public, stands apart);
* ``engine``: heyoka plumbing only (number types, the compile cache, the one chunk runner,
  the shared options); ``results``: the result convention (statuses, typed provenance);
* ``io``: run files and exports (arrays and duck-typed results in, files out);
* ``present``: figures, the report's 3D viewer, the Appendix table (draws what it is
  handed, imports no verb);
* the verbs: ``maps`` (orbit, strobe map, geometry along the rod), ``periodic`` (fixed
  points, branches, loci, the resonance chart), then ``chaos`` (indicators, sweeps, long
  streamed runs) and ``interval`` (interval proofs of periodic orbits);
* ``jobs`` (the main job ``reproduce`` and the explorer) and the command line ``cli``.
"""

from . import homogeneous
from ._checks import BadTypeError
from ._version import __version__ as __version__
from .chaos.indicators import (
    ChaosIndicators,
    IndicatorMap,
    LyapunovEstimate,
    chaotic_fraction,
    default_threshold,
    estimate_exponent,
    fli,
    indicator_map,
    indicators,
    lyapunov,
    pick_orbits,
    regular_threshold,
)
from .chaos.runs import (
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
from .chaos.spectrum import LyapunovSpectrum, lyapunov_spectrum
from .chaos.sweep import InlineExecutor, SweepCell, SweepResult, run_cell, sweep
from .engine.options import Options
from .finite import (
    BVP_PARAMETERS,
    BVP_STATUSES,
    BvpBranch,
    Clamped,
    Equilibrium,
    Ring,
    SpecialPoint,
    Tweezers,
    bvp,
    bvp_continuation,
    switch_branch,
)
from .interval.certify import (
    WRAPPING_METHODS,
    Certificate,
    StrobeEnclosure,
    certify,
    enclose_strobe,
)
from .maps.orbit import Orbit, orbit
from .maps.strobe import MapJacobian, StrobeMap, map_jacobian, strobe
from .model.params import PAPER_THETA0, RodParameters, helix_force
from .model.profiles import CosineModulus, FourierModulus, SampleFit
from .model.rod import READINGS, Rod
from .model.sequence import (
    TABLES,
    SequenceSteps,
    StepTable,
    load_table,
    sequence_profile,
    sequence_steps,
)
from .model.units import Units
from .periodic.branches import (
    PARAMETERS,
    Bifurcation,
    Branch,
    ParameterBranch,
    continuation,
    period_doubling_branch,
)
from .periodic.chart import Chart, HarmonicResonance, axis_roots, chart, resonance_table
from .periodic.core import ContinuationSettings
from .periodic.fixed_points import (
    FixedPoints,
    HelixBorn,
    PeriodicOrbit,
    classify,
    find_fixed_points,
    fixed_point,
    helix_born,
    with_amplitude,
)
from .periodic.loci import (
    CODIM2_KINDS,
    CONDITIONS,
    LOCUS_KINDS,
    Codim2,
    Locus,
    locus,
    resonance_points,
)
from .present.appendix import PAPER_COEFFICIENTS, appendix_report, appendix_rows
from .present.figures import plot_rod
from .results import BRANCH_STATUSES, NEWTON_STATUSES, ORBIT_STATUSES, Provenance

__all__ = [
    "BVP_PARAMETERS",
    "BVP_STATUSES",
    "BvpBranch",
    "Clamped",
    "Equilibrium",
    "Ring",
    "SpecialPoint",
    "Tweezers",
    "bvp",
    "bvp_continuation",
    "switch_branch",
    "FixedPoints",
    "BRANCH_STATUSES",
    "CODIM2_KINDS",
    "ContinuationSettings",
    "CONDITIONS",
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
    "SampleFit",
    "SequenceSteps",
    "StepTable",
    "TABLES",
    "Units",
    "HarmonicResonance",
    "HelixBorn",
    "helix_born",
    "resonance_table",
    "with_amplitude",
    "load_table",
    "sequence_profile",
    "sequence_steps",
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
    "LyapunovEstimate",
    "estimate_exponent",
    "LyapunovSpectrum",
    "lyapunov_spectrum",
    "pick_orbits",
    "regular_threshold",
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
