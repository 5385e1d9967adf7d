"""Both Lyapunov exponents of the strobe map: the tangent map of heyoka's variational
equations, re-orthonormalised by Gram-Schmidt (a QR factorisation) every few periods.

The strobe map is area preserving, so the two exponents sum to zero: their sum measures how
well the integrated tangent map keeps ``det = 1`` and is reported as a check, never imposed.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import MAX_PERIODS, check_count, check_fits, check_initial, check_theta_inside
from ..engine.compiled import integrator
from ..engine.runner import Ledger, Segment, progress_bar, propagate
from ..model.rod import Rod
from ..results import OrbitMessages, Provenance
from .indicators import (
    DEFAULT_MIN_BLOCKS,
    LyapunovEstimate,
    TangentSetup,
    _range_text,
    default_every,
    estimate_exponent,
    make_setup,
    record_periods,
)

__all__ = ["LyapunovSpectrum", "lyapunov_spectrum"]

#: Periods between re-orthonormalisations by default (see `lyapunov_spectrum`).
DEFAULT_QR_EVERY = 1


@dataclass(frozen=True, repr=False)
class LyapunovSpectrum(OrbitMessages):
    """Both finite-arc-length Lyapunov exponents of ``n`` orbits of the strobe map.

    Attributes
    ----------
    exponents : ndarray, shape (n, 2)
        ``(lambda_1, lambda_2)`` per unit arc length, ``lambda_1 >= lambda_2`` up to
        rounding: the accumulated ``log |R_ii|`` of the QR factorisations over ``N T``.
    s_history : ndarray, shape (m,)
        Arc lengths ``k T`` of the recorded history (the last is ``N T``).
    log_r : ndarray, shape (n, m, 2)
        Accumulated ``sum log |R_ii|`` at those arc lengths (NaN after a failure).
    final : ndarray, shape (n, 2)
        ``(theta, P_theta)`` at ``s = N T`` in the integration's type.
    period : float
        Strobe period T.
    n_periods : int
        N.
    status : ndarray of str, shape (n,)
        "ok", "non-finite", "pole" or "max-steps" per orbit (exponents NaN on failure).
    messages : tuple of str
    steps, min_step, max_step : ndarray, shape (n,)
    provenance : Provenance
    """

    exponents: np.ndarray
    s_history: np.ndarray
    log_r: np.ndarray
    final: np.ndarray
    period: float
    n_periods: int
    status: np.ndarray
    messages: tuple[str, ...]
    steps: np.ndarray
    min_step: np.ndarray
    max_step: np.ndarray
    provenance: Provenance = field(repr=False)

    @property
    def sum(self) -> np.ndarray:
        """``lambda_1 + lambda_2`` per orbit, shape (n,): zero for an area-preserving map,
        so its size is the rounding and truncation drift of ``det`` of the tangent map,
        per unit arc length. Summed from the accumulated logs (not from the two rounded
        exponents, whose sum would cancel to their rounding)."""
        return self.log_r[:, -1].sum(axis=1) / (self.n_periods * self.period)

    @property
    def periods_history(self) -> np.ndarray:
        """The recorded period counts k, shape (m,)."""
        return np.rint(self.s_history / self.period).astype(np.int64)

    @property
    def history(self) -> np.ndarray:
        """Running exponents ``log_r / s``, shape (n, m, 2)."""
        return self.log_r / self.s_history[None, :, None]

    def estimate(self, which: int = 0, *, min_blocks: int = DEFAULT_MIN_BLOCKS
                 ) -> LyapunovEstimate:
        """Error bar and convergence diagnostic of exponent ``which`` (0: the largest, 1:
        the smallest), as `ChaosIndicators.lyapunov_estimate`."""
        which = check_count("which", which, 0, 1)
        return estimate_exponent(self.s_history, self.log_r[:, :, which], self.period,
                                 min_blocks=min_blocks, status=self.status)

    def __repr__(self) -> str:
        return (f"LyapunovSpectrum({self.exponents.shape[0]} orbits, {self.n_periods} periods"
                f" of T = {self.period:.6g}; lambda_1 {_range_text(self.exponents[:, 0])},"
                f" lambda_2 {_range_text(self.exponents[:, 1])}, max |sum|"
                f" {float(np.nanmax(np.abs(self.sum))) if self.sum.size else 0.0:.2g};"
                f" {self.message})")


def lyapunov_spectrum(
    rod: Rod,
    initial: Any,
    n_periods: int,
    *,
    qr_every: int = DEFAULT_QR_EVERY,
    every: int | None = None,
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    period: float | None = None,
    batch: bool | None = None,
    threads: int | None = None,
    max_steps: int | None = None,
    progress: bool = False,
) -> LyapunovSpectrum:
    """Both Lyapunov exponents of the strobe map for each orbit.

    Parameters
    ----------
    rod : Rod
    initial : array_like, shape (n, 2)
        ``(theta, P_theta)`` at ``s = 0``.
    n_periods : int
        N (>= 1).
    qr_every : int
        Periods between re-orthonormalisations (default 1). The second column of the
        tangent map is recovered from the first by subtraction, which loses a relative
        ``eps * cond`` of the block's tangent map: keep blocks short where orbits stretch
        fast.
    every : int, optional
        Record the history every ``every`` periods (and at N); default as `indicators`.
        The records are block ends, so blocks also end there.
    tol, fp_type, prec, period, batch, threads, max_steps, progress
        As for `indicators`.

    Returns
    -------
    LyapunovSpectrum

    Raises
    ------
    TypeError, ValueError
        For a rod that is not a `Rod`, a bad ``initial``, ``n_periods``, ``qr_every``,
        ``every``, and as `indicators`.

    Notes
    -----
    heyoka's variational equations carry the 2x2 tangent map ``Phi' = J(s) Phi`` with the
    orbit. Over each block ``Phi`` starts as an orthonormal ``Q_j``; at the block's end
    ``Phi = Q_{j+1} R_{j+1}`` (Gram-Schmidt on its two columns, ``R`` upper triangular with
    a positive diagonal), and ``lambda_i = sum_j log R_{j, ii} / (N T)`` (Benettin et al.;
    Eckmann and Ruelle). ``lambda_1`` is the largest exponent (the same as `lyapunov`'s in
    the limit); since ``R_11 R_22 = det Phi`` and ``det`` of the area-preserving map's
    tangent is 1, ``lambda_1 + lambda_2`` is zero up to the integration's drift of det,
    which `LyapunovSpectrum.sum` reports. The factorisation runs in double on the
    integration's values (ample for 2x2 blocks that stretch moderately).

    References
    ----------
    G. Benettin, L. Galgani, A. Giorgilli, J.-M. Strelcyn, "Lyapunov characteristic
    exponents for smooth dynamical systems and for Hamiltonian systems; a method for
    computing all of them", Meccanica 15, 9 (1980). J.-P. Eckmann, D. Ruelle, "Ergodic
    theory of chaos and strange attractors", Rev. Mod. Phys. 57, 617 (1985).

    Examples
    --------
    >>> import kirchtaylor as kt
    >>> sp = kt.lyapunov_spectrum(kt.Rod.paper(omega_ratio=1.0, alpha=0.5), [[0.6, 0.1]], 20)
    >>> sp.exponents.shape, bool(abs(sp.sum[0]) < 1e-12)
    ((1, 2), True)
    """
    n_periods = check_count("n_periods", n_periods, 1, MAX_PERIODS)
    qr_every = check_count("qr_every", qr_every, 1, MAX_PERIODS)
    # the block ends are listed up front (8 bytes each, with a copy for their union)
    blocks = n_periods // qr_every
    check_fits(f"n_periods / qr_every = {blocks}", 24.0 * blocks)
    shape = np.shape(initial)
    setup = make_setup(rod, tol=tol, fp_type=fp_type, prec=prec, period=period,
                       renorm=qr_every, batch=batch, n=int(shape[0]) if len(shape) == 2 else 1,
                       max_steps=max_steps, threads=threads, kind="var")
    fp = setup.fp
    x0 = check_initial(initial, fp)
    check_theta_inside("initial", x0, rod.params.pole)
    every = (default_every(n_periods) if every is None
             else check_count("every", every, 1, MAX_PERIODS))
    ks = record_periods(n_periods, every)
    n = x0.shape[0]
    x = np.empty((n, 6), dtype=x0.dtype)
    x[:, :2] = x0
    x[:, 2:] = fp.array([1.0, 0.0, 0.0, 1.0])
    ledger = Ledger(n)
    logs = np.zeros((n, 2))
    log_r = np.full((n, ks.size, 2), np.nan)
    bar = progress_bar(progress, n * n_periods, "spectrum")
    stops = np.union1d(np.arange(qr_every, n_periods + 1, qr_every), ks)
    try:
        with setup.pool(n) as pool:
            k0, j = 0, 0
            for k1 in stops:
                k1 = int(k1)
                n_alive = ledger.alive().size
                _block(setup, ledger, x, logs, k0, k1, pool)
                if j < ks.size and ks[j] == k1:
                    log_r[:, j] = logs
                    j += 1
                bar.update(n_alive * (k1 - k0))
                k0 = k1
    finally:
        bar.close()
    t = setup.period
    prov = Provenance.of(rod, fp, integrator(setup.spec).tol, setup.tol_requested, period=t,
                         n_periods=n_periods, batch=setup.spec.batch, qr_every=qr_every,
                         every=every, method="qr-var")
    return LyapunovSpectrum(logs / (n_periods * t), ks * t, log_r, x[:, :2].copy(), t,
                            n_periods, ledger.status.copy(), tuple(ledger.messages),
                            ledger.steps.copy(), ledger.min_step.copy(),
                            ledger.max_step.copy(), prov)


def _block(setup: TangentSetup, ledger: Ledger, x: np.ndarray, logs: np.ndarray, k0: int,
           k1: int, pool: ThreadPoolExecutor | None) -> None:
    """Integrate the living orbits from ``k0 T`` to ``k1 T``, factor their tangent maps,
    restart them from ``Q`` (in place)."""
    alive = ledger.alive()
    if alive.size == 0:
        return
    t = setup.period_fp
    org = setup.origin(k0)
    grid = np.array([(k0 - org) * t, (k1 - org) * t],
                    dtype=x.dtype if setup.spec.batch == 1 else float)
    s_shift = org * float(t)
    ends = np.full((alive.size, 6), np.nan, dtype=x.dtype)

    def on_segment(j: int, seg: Segment) -> None:
        if ledger.record(alive[j], seg, s_shift) and seg.grid is not None:
            ends[j] = seg.grid[-1]

    propagate(setup.spec, list(setup.pars), x[alive], t0=grid[0], grid=grid,
              on_segment=on_segment, pool=pool,
              budget=lambda idx: ledger.remaining(alive[idx], setup.max_steps, k1 - k0))
    s_end = k1 * setup.period
    for j, i in enumerate(alive):
        if ledger.status[i] != "ok":
            logs[i] = np.nan
            continue
        e = ends[j].astype(float)
        if not np.isfinite(e).all():
            ledger.fail(i, "non-finite", s_end)
            logs[i] = np.nan
            continue
        if setup.rod.params.pole == 0 and not 0 < e[0] < math.pi:
            ledger.fail(i, "pole", s_end, f" (theta = {e[0]:.6g})")
            logs[i] = np.nan
            continue
        # state layout: theta, P, dtheta/dtheta0, dtheta/dP0, dP/dtheta0, dP/dP0; the
        # columns of Phi are the images of the two basis vectors
        c1 = np.array([e[2], e[4]])
        c2 = np.array([e[3], e[5]])
        r11 = math.hypot(*c1)
        q1 = c1 / r11
        w = c2 - (q1 @ c2) * q1
        r22 = math.hypot(*w)
        if not (r11 > 0 and r22 > 0):
            ledger.fail(i, "non-finite", s_end, " (singular tangent map)")
            logs[i] = np.nan
            continue
        q2 = w / r22
        logs[i, 0] += math.log(r11)
        logs[i, 1] += math.log(r22)
        x[i, :2] = ends[j, :2]
        x[i, 2:] = setup.fp.array([q1[0], q2[0], q1[1], q2[1]])
