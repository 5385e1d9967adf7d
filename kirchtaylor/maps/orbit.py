"""One orbit with its 3D shape: theta, P_theta, psi, the centreline x(s) and the invariant K,
all integrated in the same Taylor integration."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .._checks import check_count, check_finite, check_fits, check_initial, check_theta_inside
from ..engine.compiled import checkout, pack_pars, spec_for
from ..engine.options import Options
from ..engine.runner import default_step_budget, failure_text, outcome_status, step_callback
from ..model.equations import pole_terms
from ..model.profiles import CosineModulus
from ..model.rod import Rod
from ..results import Provenance, ResultRepr
from . import geometry as _geometry
from .strobe import check_rod

__all__ = ["Orbit", "orbit"]


@dataclass(frozen=True, repr=False)
class Orbit(ResultRepr):
    """A sampled orbit and the rod it describes.

    Attributes
    ----------
    s : ndarray, shape (m,)
        Arc lengths of the samples (``m <= n_samples``: fewer when the orbit failed).
    theta, p_theta, psi : ndarray, shape (m,)
        Euler angle theta, its momentum, and the precession angle psi (psi(0) = 0).
    phi : ndarray, shape (m,)
        The third Euler angle (rotation of the material frame about the tangent), from
        ``phi' = P_phi/(Gamma0 mu) - psi' cos theta`` with ``mu = 1``: the centreline does
        not depend on mu (it enters only through phi), so this is the twist of a rod of
        uniform twist stiffness Gamma0. ``phi(0) = 0``.
    xyz : ndarray, shape (m, 3)
        Centreline ``x(s)``, ``x(0) = 0``, ``e3`` along the force.
    K : ndarray, shape (m,)
        ``H(s) - integral_0^s dH/ds``, constant along an exact solution (drift diagnostic).
    status : str
        One of `kirchtaylor.ORBIT_STATUSES` ("ok", "non-finite", "pole", "max-steps").
    message : str
        "completed", or what happened and at which arc length.
    steps, min_step, max_step : int, float, float
        Taylor-step statistics.
    provenance : Provenance
        Rod, precision, versions, ``s_start``, ``s_end``.
    h_scale : float
        The largest term of H at the start, the scale of `k_drift`.

    Geometry along the rod (each property's docstring gives its formula): ``curvature``,
    ``torsion``, ``twist`` (twist density), ``accumulated_twist`` (arrays, shape (m,)),
    ``writhe`` (float, turns), ``writhe_along`` (array), ``twist_number`` and
    ``linking_number`` (floats, turns), ``frame`` (d1, d2, d3); `save` writes files.
    """

    s: np.ndarray
    theta: np.ndarray
    p_theta: np.ndarray
    psi: np.ndarray
    phi: np.ndarray
    xyz: np.ndarray
    K: np.ndarray
    status: str
    message: str
    steps: int
    min_step: float
    max_step: float
    provenance: Provenance = field(repr=False)
    h_scale: float = 1.0

    @property
    def ok(self) -> bool:
        """The integration reached ``s_end``."""
        return self.status == "ok"

    @cached_property
    def rod(self) -> Rod:
        """The rod integrated (rebuilt from the provenance)."""
        return self.provenance.rod()

    # the formulas live in _geometry (arrays in, arrays out); these only feed them
    @property
    def curvature(self) -> np.ndarray:
        """Curvature of the centreline, ``sqrt(theta'^2 + psi'^2 sin^2 theta)``, shape (m,)."""
        return _geometry.curvature(self.rod, self.s, self.theta, self.p_theta)

    @property
    def torsion(self) -> np.ndarray:
        """Frenet torsion of the centreline, shape (m,) (``psi' cos theta`` on a helix)."""
        return _geometry.torsion(self.rod, self.s, self.theta, self.p_theta)

    @property
    def twist(self) -> np.ndarray:
        """Twist density ``phi' + psi' cos theta`` (rad per unit length), shape (m,)."""
        return _geometry.twist_density(self.rod, self.s)

    @property
    def accumulated_twist(self) -> np.ndarray:
        """Integral of the twist density from the start (rad), shape (m,)."""
        return _geometry.accumulated_twist(self.rod, self.s)

    @property
    def advance(self) -> int:
        """``sigma``: +1 if the piece advances along ``e3`` (``z_end >= z_start``), -1 along
        ``-e3`` (the paper's helix, theta0 > pi/2); the writhe's reference is ``sigma e3``."""
        return _geometry.advance_sign(self.xyz)

    @property
    def writhe_along(self) -> np.ndarray:
        """Fuller's writhe from the start to each sample (turns), shape (m,), relative to a
        straight rod along the direction of advance ``sigma e3`` (see `advance`):
        ``2 pi Wr(s) = sigma integral psi' (1 - sigma cos theta) ds``."""
        return _geometry.writhe_along(self.rod, self.s, self.psi, self.phi, self.advance)

    @property
    def writhe(self) -> float:
        """Fuller's writhe of the whole piece (turns) relative to a straight rod along the
        direction it advances: ``(1 - cos gamma)`` per turn of a helix whose tangent makes
        the angle gamma with that direction, negative for a left-handed one. The Gauss
        double integral of the open piece differs from it by a bounded end term (see the
        guide, "Drawing a rod, its geometry, and files")."""
        return _geometry.last(self.writhe_along)

    @property
    def twist_number(self) -> float:
        """``Tw``: the accumulated twist of the whole piece in turns."""
        return _geometry.last(self.accumulated_twist) / (2 * math.pi)

    @property
    def linking_number(self) -> float:
        """``Lk = Tw + Wr = (sigma Delta psi + Delta phi)/2 pi`` (turns): the rotation of the
        end frame about the direction of advance ``sigma e3``."""
        return self.twist_number + self.writhe

    @property
    def frame(self) -> np.ndarray:
        """The material frame ``(d1, d2, d3)`` at each sample, shape (m, 3, 3)."""
        return _geometry.material_frame(self.theta, self.psi, self.phi)

    def save(self, path: Any, *, units: Any = None) -> Any:
        """Write this orbit to ``path``: ``.csv``, ``.npz``, ``.h5``/``.hdf5`` or ``.vtp``
        (ParaView) by suffix: every column with its units and the attributes (CSV ``# key:
        value`` lines, NPZ/HDF5 metadata, VTK field data). With ``units`` (a
        `kirchtaylor.Units`) also the rod in nm and the units themselves. Returns the
        path."""
        from ..io.export import save_orbit

        return save_orbit(self, path, units=units)

    @property
    def k_drift(self) -> float:
        """``max |K - K(0)|`` relative to the largest term of H at s = 0."""
        if self.K.size == 0:  # the orbit failed before its first sample
            return math.nan
        return float(np.max(np.abs(self.K - self.K[0]))) / self.h_scale

    def max_deviation(self, theta0: float) -> float:
        """``max_s |theta(s) - theta0|`` (the Appendix's measure); NaN without samples."""
        if self.theta.size == 0:
            return math.nan
        return float(np.max(np.abs(self.theta.astype(float) - theta0)))


def orbit(
    rod: Rod,
    initial: Any,
    s_end: float,
    n_samples: int = 1001,
    *,
    s_start: float = 0.0,
    psi0: float = 0.0,
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    max_steps: int | None = None,
) -> Orbit:
    """Integrate one orbit from ``s_start`` to ``s_end`` and reconstruct the rod.

    Parameters
    ----------
    rod : Rod
    initial : array_like, shape (2,)
        ``(theta, P_theta)`` at ``s_start``.
    s_end : float
        Final arc length (may be below ``s_start``: backward integration).
    n_samples : int
        Samples on the uniform grid from ``s_start`` to ``s_end``, >= 2.
    psi0 : float
        psi at ``s_start`` (the centreline starts at the origin).
    tol, fp_type, prec, max_steps
        See `kirchtaylor.Options`; the default step budget is 10,000 steps per period of the
        profile (of the homogeneous small oscillation, ``2 pi / omega0``, for a homogeneous
        rod).

    Returns
    -------
    Orbit

    Raises
    ------
    TypeError, ValueError
        For a rod that is not a `Rod`, a bad ``initial`` (theta on or beyond a singular
        pole included), non-finite ``s_end``/``s_start``/``psi0``, ``n_samples < 2``, and as
        `kirchtaylor.Options`.

    Notes
    -----
    The state ``(theta, P_theta, psi, x, y, z, W, phi)`` obeys Hamilton's equations (paper
    eq. 1), ``psi' = (P_psi - P_phi cos theta)/(E sin^2 theta)``, the tangent of eq. (7) and
    ``W' = dH/ds``; ``K = H - W`` is conserved for any ``E(s)``;
    ``phi' = P_phi/Gamma0 - psi' cos theta`` (twist stiffness ``Gamma0 mu`` with ``mu = 1``).

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> o = orbit(rod, (rod.theta0, 0.0), 100.0, 11)
    >>> o.xyz.shape, o.status
    ((11, 3), 'ok')
    """
    check_rod(rod)
    opts = Options(tol=tol, fp_type=fp_type, prec=prec, max_steps=max_steps)
    fp = opts.fp
    x0 = check_initial(initial, fp, pairs=False)
    check_theta_inside("initial", x0, rod.params.pole)
    for name, v in (("s_end", s_end), ("s_start", s_start), ("psi0", psi0)):
        check_finite(name, v)
    n_samples = check_count("n_samples", n_samples, 2)
    # the grid, heyoka's output and this result's arrays: ~3 copies of 8 numbers a sample
    check_fits(f"n_samples = {n_samples}", 24.0 * n_samples * max(8, x0.itemsize))
    h_scale = _h_scale(rod, float(x0[0, 0]), float(x0[0, 1]))
    if not abs(float(x0[0, 1])) < 1e154:  # P_theta^2/2 would not fit a double
        # (a start deep in the pole's wall is integrated, and ends "non-finite")
        raise ValueError(f"initial {x0[0].tolist()!r} has a P_theta too large: its energy"
                         " P_theta^2/2 overflows a double")
    ref_period = rod.period if rod.period is not None else 2 * math.pi / rod.omega0
    n_per = abs(float(s_end) - float(s_start)) / ref_period
    if opts.max_steps is None and default_step_budget(n_per) >= 2**62:
        raise ValueError(f"s_end - s_start spans {n_per:.3g} periods, beyond what a step"
                         " budget can count (about 4.6e14 periods): ask for fewer")
    budget = default_step_budget(n_per) if opts.max_steps is None else opts.max_steps
    spec = spec_for(rod, "shape", fp, opts.tol)
    # psi and x are integrated scaled by 1/length (see model.equations.rhs)
    scale = fp.scalar(1.0) / max(fp.scalar(1.0), abs(fp.scalar(s_end) - fp.scalar(s_start)))
    s0, s1 = fp.scalar(s_start), fp.scalar(s_end)
    grid = np.array([s0 + (s1 - s0) * fp.scalar(i) / fp.scalar(n_samples - 1)
                     for i in range(n_samples)], dtype=x0.dtype)
    grid[-1] = s1
    steps = np.diff(grid.astype(float)) if fp.name == "double" else np.diff(grid)
    if not (np.all(steps > 0) or np.all(steps < 0)):
        # heyoka would say "A non-monotonic time grid was passed to propagate_grid()"
        raise ValueError(f"s_end = {float(s_end)!r} and s_start = {float(s_start)!r} do not"
                         f" leave room for {n_samples} distinct samples in {fp.name}"
                         " (equal ends, or a span below the rounding of s there)")
    pars = np.concatenate([fp.array(pack_pars(rod, rod.omega)),
                           [scale, 1 / fp.scalar(rod.params.gamma0)]])
    state = fp.array([x0[0, 0], x0[0, 1], psi0 * scale, 0, 0, 0, 0, 0])
    with checkout(spec, s0, state, pars) as ta:
        outcome, min_h, max_h, nsteps, *_, out = ta.propagate_grid(grid, max_steps=budget,
                                                               **step_callback())
        t_reached, tol_used = float(ta.time), ta.tol
    status = outcome_status(outcome)
    m = 0 if out is None else out.shape[0]
    out = np.zeros((0, 8), dtype=x0.dtype) if out is None else out
    if status == "ok" and rod.params.pole == 0:
        th = out[:, 0].astype(float)
        outside = ~((th > 0) & (th < math.pi))
        if outside.any():
            m = int(np.argmax(outside))
            status = "pole"
    s = grid[:m]
    out = out[:m]
    # a NaN step leaves a NaN time: the last grid point reached is what we know
    s_fail = float(grid[m]) if status == "pole" or not math.isfinite(t_reached) else t_reached
    msg = "completed" if status == "ok" else failure_text(status, s_fail)
    k = _k_invariant(rod, fp, s, out) if m else np.zeros(0, dtype=x0.dtype)
    prov = Provenance.of(rod, fp, tol_used, opts.tol, s_start=float(s_start),
                         s_end=float(s_end))
    return Orbit(s, out[:, 0], out[:, 1], out[:, 2] / scale, out[:, 7] / scale,
                 out[:, 3:6] / scale, k, status, msg, int(nsteps),
                 abs(float(min_h)) if nsteps else math.nan,
                 abs(float(max_h)) if nsteps else math.nan, prov, h_scale)


def _k_invariant(rod: Rod, fp: Any, s: np.ndarray, out: np.ndarray) -> np.ndarray:
    """K = H - W in the integration's type (so a real128 run shows real128 drift); numpy's
    ufuncs work on heyoka's real128 and real dtypes."""
    a, b, force = (fp.scalar(v) for v in (rod.params.p_psi, rod.params.p_phi,
                                          rod.params.force))
    th, p, w = out[:, 0], out[:, 1], out[:, 6]
    c, sn = np.cos(th), np.sin(th)
    e = _modulus_fp(rod, fp, s)
    bend = pole_terms(a, b, c, sn, rod.params.pole)[2]
    return (p**2 / 2 + bend) / e + force * c - w


def _modulus_fp(rod: Rod, fp: Any, s: np.ndarray) -> Any:
    if rod.modulus is None:
        return fp.scalar(1.0)
    m = rod.modulus
    w = fp.scalar(m.omega)
    if isinstance(m, CosineModulus):
        return 1 + fp.scalar(m.alpha) * np.cos(w * s)
    e = fp.scalar(0.0)
    for k, (ck, dk) in enumerate(zip(m.cos_coeffs, m.sin_coeffs, strict=True), 1):
        e = e + fp.scalar(ck) * np.cos(k * w * s) + fp.scalar(dk) * np.sin(k * w * s)
    return 1 + fp.scalar(m.amplitude) * e


def _h_scale(rod: Rod, theta: float, p: float) -> float:
    """The largest term of H at the start: the scale K's drift is measured against."""
    a, b, force = rod.params.p_psi, rod.params.p_phi, rod.params.force
    sn = math.sin(theta)
    bend = (a - b * math.cos(theta)) ** 2 / (2 * sn**2) if sn else 0.0
    # p * p (not p**2, which raises OverflowError): an overflow shows as inf
    return max(p * p / 2, bend, abs(force * math.cos(theta)), abs(force))
