"""One orbit with its 3D shape: theta, P_theta, psi, the centreline x(s) and the invariant K,
all integrated in the same Taylor integration."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._profiles import CosineModulus
from ._rod import Rod
from ._strobe import default_step_budget
from ._system import integrator, pack_pars, pole_terms, provenance, resolve_fp, spec_for
from ._validate import check_count, check_initial, check_tol, failure_text, outcome_status

__all__ = ["Orbit", "orbit"]


@dataclass(frozen=True)
class Orbit:
    """A sampled orbit and the rod it describes.

    Attributes
    ----------
    s : ndarray, shape (m,)
        Arc lengths of the samples (``m <= n_samples``: fewer when the orbit failed).
    theta, p_theta, psi : ndarray, shape (m,)
        Euler angle theta, its momentum, and the precession angle psi (psi(0) = 0).
    xyz : ndarray, shape (m, 3)
        Centreline ``x(s)``, ``x(0) = 0``, ``e3`` along the force.
    K : ndarray, shape (m,)
        ``H(s) - integral_0^s dH/ds``, constant along an exact solution (drift diagnostic).
    status : str
        "ok", "non-finite", "pole" or "max-steps"; ``message`` says more.
    steps, min_step, max_step : int, float, float
        Taylor-step statistics.
    """

    s: np.ndarray
    theta: np.ndarray
    p_theta: np.ndarray
    psi: np.ndarray
    xyz: np.ndarray
    K: np.ndarray
    status: str
    message: str
    steps: int
    min_step: float
    max_step: float
    provenance: dict[str, Any] = field(repr=False)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def k_drift(self) -> float:
        """``max |K - K(0)|`` relative to the largest term of H at s = 0."""
        if self.K.size == 0:  # the orbit failed before its first sample
            return math.nan
        return float(np.max(np.abs(self.K - self.K[0]))) / self.provenance["h_scale"]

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
        As for `strobe`; the default step budget counts periods of the profile (of the
        homogeneous small oscillation, ``2 pi / omega0``, for a homogeneous rod).

    Returns
    -------
    Orbit

    Raises
    ------
    ValueError
        For a bad ``initial``, non-finite ``s_end``/``s_start``, ``n_samples < 2``.

    Notes
    -----
    The state ``(theta, P_theta, psi, x, y, z, W)`` obeys Hamilton's equations (paper eq. 1),
    ``psi' = (P_psi - P_phi cos theta)/(E sin^2 theta)``, the tangent of eq. (7) and
    ``W' = dH/ds``; ``K = H - W`` is conserved for any ``E(s)``.

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> o = orbit(rod, (rod.theta0, 0.0), 100.0, 11)
    >>> o.xyz.shape, o.status
    ((11, 3), 'ok')
    """
    if not isinstance(rod, Rod):
        raise ValueError(f"rod must be a Rod, but it is {rod!r} instead")
    fp = resolve_fp(fp_type, prec)
    x0 = check_initial(initial, fp)
    if x0.shape[0] != 1:
        raise ValueError(f"initial must be one (theta, p_theta) pair, but it has shape"
                         f" {np.shape(initial)}")
    for name, v in (("s_end", s_end), ("s_start", s_start), ("psi0", psi0)):
        if not math.isfinite(float(v)):
            raise ValueError(f"{name} must be finite, but it is {v!r} instead")
    n_samples = check_count("n_samples", n_samples, 2)
    ref_period = rod.period if rod.period is not None else 2 * math.pi / rod.omega0
    max_steps = (default_step_budget(abs(float(s_end) - float(s_start)) / ref_period)
                 if max_steps is None else check_count("max_steps", max_steps, 1))
    ta = integrator(spec_for(rod, "shape", fp, check_tol(tol)))
    # psi and x are integrated scaled by 1/length (see _system.rhs)
    scale = fp.scalar(1.0) / max(fp.scalar(1.0), abs(fp.scalar(s_end) - fp.scalar(s_start)))
    ta.pars[:] = np.concatenate([fp.array(pack_pars(rod, rod.omega)), [scale]])
    ta.time = fp.scalar(s_start)
    ta.state[:] = fp.array([x0[0, 0], x0[0, 1], psi0 * scale, 0, 0, 0, 0])
    s0, s1 = fp.scalar(s_start), fp.scalar(s_end)
    grid = np.array([s0 + (s1 - s0) * fp.scalar(i) / fp.scalar(n_samples - 1)
                     for i in range(n_samples)], dtype=x0.dtype)
    grid[-1] = s1
    outcome, min_h, max_h, nsteps, *_, out = ta.propagate_grid(grid, max_steps=max_steps)
    status = outcome_status(outcome)
    m = 0 if out is None else out.shape[0]
    out = np.zeros((0, 7), dtype=x0.dtype) if out is None else out
    if status == "ok" and rod.params.pole == 0:
        th = out[:, 0].astype(float)
        outside = ~((th > 0) & (th < math.pi))
        if outside.any():
            m = int(np.argmax(outside))
            status = "pole"
    s = grid[:m]
    out = out[:m]
    s_fail = float(grid[m]) if status == "pole" or not math.isfinite(float(ta.time)) else float(
        ta.time)  # a NaN step leaves a NaN time: the last grid point reached is what we know
    msg = "" if status == "ok" else failure_text(status, s_fail)
    k = _k_invariant(rod, fp, s, out) if m else np.zeros(0, dtype=x0.dtype)
    h_scale = _h_scale(rod, float(x0[0, 0]), float(x0[0, 1]))
    prov = provenance(rod, fp, ta.tol, s_start=float(s_start), s_end=float(s_end),
                      h_scale=h_scale)
    return Orbit(s, out[:, 0], out[:, 1], out[:, 2] / scale, out[:, 3:6] / scale, k, status, msg,
                 int(nsteps), abs(float(min_h)) if nsteps else math.nan,
                 abs(float(max_h)) if nsteps else math.nan, prov)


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
    e = fp.scalar(1.0)
    for k, (ck, dk) in enumerate(zip(m.cos_coeffs, m.sin_coeffs, strict=True), 1):
        e = e + fp.scalar(ck) * np.cos(k * w * s) + fp.scalar(dk) * np.sin(k * w * s)
    return e


def _h_scale(rod: Rod, theta: float, p: float) -> float:
    """The largest term of H at the start: the scale K's drift is measured against."""
    a, b, force = rod.params.p_psi, rod.params.p_phi, rod.params.force
    sn = math.sin(theta)
    bend = (a - b * math.cos(theta)) ** 2 / (2 * sn**2) if sn else 0.0
    return max(p**2 / 2, bend, abs(force * math.cos(theta)), abs(force))
