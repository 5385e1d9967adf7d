"""Multiple shooting for a finite rod: the unknowns, the residual of the end conditions and
of the continuity at the nodes, its exact Jacobian, and a damped Newton method.

The rod ``[0, L]`` is cut into ``K`` equal segments of length ``h``. Every segment is
integrated in its own frame (start at the origin, frame the identity), by the one compiled
variational system of `equations`: the Kirchhoff equations are equivariant under rigid
motions, so a segment starting at ``rho_k`` with frame ``D_k`` is the local solution moved
there, and the derivatives with respect to the node's position and frame follow from the
chain rule without integrating anything more.

Unknowns (scaled by the segment length, see `equations`): the force ``nu = h^2 n``
(unless the end condition gives it), the moment ``mu_0 = h m(0)`` (lab frame), and at every
inner node ``k = 1 .. K-1`` its position ``rho_k``, a rotation ``delta_k`` of its frame
(applied to the node's frame and reset after each step, so the frame never degenerates) and
its moment ``mu_k`` (lab frame).

A perturbation of the state at a point of the rod is ``(d rho, d theta, d mu, d nu)``: the
position, the rotation vector of the frame (``d d_i = d theta x d_i``), the moment and the
force, 12 numbers in the lab frame. `transfer` maps it from a segment's start to any point
of the segment; composed over segments it is the matrix of Jacobi fields `stability` reads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import heyoka as hy
import numpy as np

from . import equations as eqs

__all__ = ["Iterate", "Newton", "Problem", "hat", "newton", "rotation"]


def hat(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix: ``hat(a) @ b = a x b``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rotation(v: np.ndarray) -> np.ndarray:
    """The rotation matrix of the rotation vector ``v`` (Rodrigues)."""
    a = float(np.linalg.norm(v))
    k = hat(v)
    if a < 1e-8:
        return np.eye(3) + k + 0.5 * k @ k
    return np.eye(3) + math.sin(a) / a * k + (1 - math.cos(a)) / a**2 * k @ k


def _mismatch(target: np.ndarray, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                               np.ndarray]:
    """``0.5 sum_i t_i x f_i`` (the rotation vector from ``target`` to ``frame`` to first
    order; rows are directors) and its derivatives with respect to a rotation of ``frame``
    and of ``target``."""
    res = 0.5 * sum(np.cross(target[i], frame[i]) for i in range(3))
    d_frame = -0.5 * sum(hat(target[i]) @ hat(frame[i]) for i in range(3))
    d_target = 0.5 * sum(hat(frame[i]) @ hat(target[i]) for i in range(3))
    return np.asarray(res), np.asarray(d_frame), np.asarray(d_target)


@dataclass(frozen=True)
class Problem:
    """What a shooting solve needs: the rod's numbers, the segments and the end kind."""

    structure: tuple[Any, ...]
    values: tuple[float, ...]
    inv_c: float
    length: float
    n_segments: int
    kind: str  # "clamped", "tweezers", "ring"
    target_position: np.ndarray  # scaled by h
    target_frame: np.ndarray
    fixed_nu: np.ndarray | None  # tweezers: the given force (scaled)
    phase: np.ndarray | None  # axisymmetric: m(0) . phase = 0 pins the rotation about e3
    tol: float | None = None

    @property
    def h(self) -> float:
        return self.length / self.n_segments

    @property
    def n_unknowns(self) -> int:
        return (0 if self.fixed_nu is not None else 3) + 3 + 9 * (self.n_segments - 1)

    def node_columns(self, k: int) -> slice:
        """Columns of node k's unknowns (rho, delta, mu; node 0: mu only)."""
        off = 0 if self.fixed_nu is not None else 3
        if k == 0:
            return slice(off, off + 3)
        start = off + 3 + 9 * (k - 1)
        return slice(start, start + 9)


@dataclass(frozen=True)
class Iterate:
    """A point of the shooting unknowns: the force, and per node position, frame and
    moment (all scaled; node 0 at the origin with the identity frame)."""

    nu: np.ndarray  # (3,)
    rho: np.ndarray  # (K, 3)
    frames: np.ndarray  # (K, 3, 3), rows d1 d2 d3
    mu: np.ndarray  # (K, 3)

    def vector(self, prob: Problem) -> np.ndarray:
        parts = [] if prob.fixed_nu is not None else [self.nu]
        parts.append(self.mu[0])
        for k in range(1, prob.n_segments):
            parts += [self.rho[k], np.zeros(3), self.mu[k]]
        return np.concatenate(parts)

    def step(self, prob: Problem, dx: np.ndarray) -> Iterate:
        """The iterate moved by ``dx`` (rotations applied to the node frames)."""
        nu = prob.fixed_nu if prob.fixed_nu is not None else self.nu + dx[:3]
        rho, frames, mu = self.rho.copy(), self.frames.copy(), self.mu.copy()
        cols = prob.node_columns(0)
        mu[0] = mu[0] + dx[cols]
        for k in range(1, prob.n_segments):
            d = dx[prob.node_columns(k)]
            rho[k] = rho[k] + d[:3]
            frames[k] = frames[k] @ rotation(d[3:6]).T
            mu[k] = mu[k] + d[6:]
        return Iterate(nu, rho, frames, mu)


def run_segment(prob: Problem, it: Iterate, k: int, sigmas: Any = None
                ) -> tuple[str, np.ndarray]:
    """Integrate segment ``k`` of iterate ``it`` to ``sigma = 1`` (or over the grid
    ``sigmas``): ``(outcome, states)``, states of shape (n, 84) in the segment's frame."""
    ta = _loaded(prob, it, k)
    if sigmas is None:
        oc = ta.propagate_until(1.0, max_steps=100_000)[0]
        return _outcome(oc), ta.state.copy()[None, :]
    res = ta.propagate_grid(np.asarray(sigmas, dtype=float), max_steps=100_000)
    out = res[-1]
    return _outcome(res[0]), (np.zeros((0, 84)) if out is None else out)


def _loaded(prob: Problem, it: Iterate, k: int) -> Any:
    """This thread's segment integrator set to the start of segment ``k`` of ``it`` (in the
    segment's own frame)."""
    ta = eqs.integrator(prob.structure, prob.tol)
    dk = it.frames[k]
    ta.time = 0.0
    ta.state[:] = eqs.pack(dk @ it.mu[k])
    ta.pars[:] = eqs.segment_pars(dk @ it.nu, prob.inv_c, k * prob.h, prob.h, prob.values,
                                  len(ta.pars))
    return ta


def dense_segment(prob: Problem, it: Iterate, k: int) -> tuple[str, Any]:
    """Integrate segment ``k`` to ``sigma = 1`` with heyoka's continuous output: ``(outcome,
    c_output)``, ``c_output(sigma)`` the state (84,) anywhere in the segment."""
    ta = _loaded(prob, it, k)
    res = ta.propagate_until(1.0, max_steps=100_000, c_output=True)
    return _outcome(res[0]), res[4]


def _outcome(oc: Any) -> str:
    if oc == hy.taylor_outcome.time_limit:
        return "ok"
    if oc == hy.taylor_outcome.step_limit:
        return "max-steps"
    return "non-finite"


def transfer(prob: Problem, it: Iterate, k: int, y: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """From one state row ``y`` of segment ``k``: the lab position, frame (rows) and
    moment there, and the 12 x 12 transfer of perturbations ``(d rho, d theta, d mu, d nu)``
    from the segment's start to that point."""
    dk, q = it.frames[k], it.frames[k].T
    rl, d1l, d3l, ml = y[0:3], y[3:6], y[6:9], y[9:12]
    jl = y[12:84].reshape(12, 6)
    d2l = np.cross(d3l, d1l)
    j_d2 = -hat(d1l) @ jl[6:9] + hat(d3l) @ jl[3:6]
    jloc = [jl[0:3], jl[3:6], j_d2, jl[6:9], jl[9:12]]  # rho, d1, d2, d3, mu
    # local inputs (mu_loc = D mu, nu_loc = D nu) from (d rho_k, d theta_k, d mu_k, d nu)
    g = np.zeros((6, 12))
    g[0:3, 3:6] = dk @ hat(it.mu[k])
    g[0:3, 6:9] = dk
    g[3:6, 3:6] = dk @ hat(it.nu)
    g[3:6, 9:12] = dk
    lab_vec = [q @ rl, q @ d1l, q @ d2l, q @ d3l, q @ ml]
    dlab = []
    for v, jb in zip(lab_vec, jloc, strict=True):
        blk = q @ jb @ g
        blk[:, 3:6] -= hat(v)
        dlab.append(blk)
    dlab[0][:, 0:3] += np.eye(3)
    frame = np.array(lab_vec[1:4])
    t = np.zeros((12, 12))
    t[0:3] = dlab[0]
    t[3:6] = 0.5 * sum(hat(frame[i]) @ dlab[1 + i] for i in range(3))
    t[6:9] = dlab[4]
    t[9:12, 9:12] = np.eye(3)
    return it.rho[k] + lab_vec[0], frame, lab_vec[4], t


@dataclass
class Evaluation:
    """The residual (and Jacobian) at an iterate, or the failure of an integration."""

    ok: bool
    residual: np.ndarray
    jacobian: np.ndarray | None = None
    message: str = ""
    ends: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # position, frame, moment
    jac_nu: np.ndarray | None = None  # d residual / d nu (also when the force is given)


def evaluate(prob: Problem, it: Iterate, jacobian: bool = True) -> Evaluation:
    """Residual of the continuity and end conditions at ``it``, with its Jacobian."""
    kk = prob.n_segments
    n_rows = 9 * (kk - 1) + (3 if prob.kind == "tweezers" else 6)
    n_rows += 1 if prob.phase is not None else 0
    res = np.zeros(n_rows)
    jac = np.zeros((n_rows, prob.n_unknowns)) if jacobian else None
    jac_nu = np.zeros((n_rows, 3)) if jacobian else None
    nu_cols = None if prob.fixed_nu is not None else slice(0, 3)
    end = None
    for k in range(kk):
        oc, states = run_segment(prob, it, k)
        if oc != "ok" or not np.isfinite(states).all():
            where = f"s = {k * prob.h:.6g} .. {(k + 1) * prob.h:.6g}"
            return Evaluation(False, res, None,
                              f"the integration of the segment {where} failed ({oc})")
        r_end, f_end, m_end, t = transfer(prob, it, k, states[0])
        row = 9 * k
        if k < kk - 1:
            fr, a, b = _mismatch(it.frames[k + 1], f_end)
            res[row:row + 3] = r_end - it.rho[k + 1]
            res[row + 3:row + 6] = fr
            res[row + 6:row + 9] = m_end - it.mu[k + 1]
            rows_t = np.zeros((9, 12))
            rows_t[0:3] = t[0:3]
            rows_t[3:6] = a @ t[3:6]
            rows_t[6:9] = t[6:9]
            nxt = np.zeros((9, 9))
            nxt[0:3, 0:3] = -np.eye(3)
            nxt[3:6, 3:6] = b
            nxt[6:9, 6:9] = -np.eye(3)
            if jac is not None:
                jac[row:row + 9, prob.node_columns(k + 1)] = nxt
        else:
            end = (r_end, f_end, m_end)
            fr, a, _ = _mismatch(prob.target_frame, f_end)
            if prob.kind == "tweezers":
                res[row:row + 3] = fr
                rows_t = a @ t[3:6]
            else:
                res[row:row + 3] = r_end - prob.target_position
                res[row + 3:row + 6] = fr
                rows_t = np.vstack([t[0:3], a @ t[3:6]])
        if jac is not None:
            n = rows_t.shape[0]
            cols = prob.node_columns(k)
            jac[row:row + n, cols] += rows_t[:, 6:9] if k == 0 else rows_t[:, 0:9]
            assert jac_nu is not None
            jac_nu[row:row + n] += rows_t[:, 9:12]
            if nu_cols is not None:
                jac[row:row + n, nu_cols] += rows_t[:, 9:12]
    if prob.phase is not None:
        res[-1] = float(prob.phase @ it.mu[0])
        if jac is not None:
            jac[-1, prob.node_columns(0)] = prob.phase
    return Evaluation(True, res, jac, "", end, jac_nu)


@dataclass(frozen=True)
class Newton:
    """How a Newton solve ended."""

    status: str
    message: str
    iterate: Iterate
    residual: float
    iterations: int
    evaluation: Evaluation | None = field(default=None, repr=False)


NEWTON_TOL = 1e-13
"""The residual (scaled: positions in segment lengths, frames in radians) below which a
solve has converged; a solve that stops improving below 1e-9 has reached its rounding floor
and has converged as well."""


def newton(prob: Problem, it: Iterate, *, max_iterations: int = 40,
           tol: float = NEWTON_TOL) -> Newton:
    """Damped Newton (least squares steps, which also carry a pinned symmetry's extra
    equation and a rank-deficient Jacobian) from ``it``."""
    ev = evaluate(prob, it)
    if not ev.ok:
        return Newton("flow-failed", ev.message, it, math.inf, 0, ev)
    norm = float(np.abs(ev.residual).max())
    for i in range(max_iterations):
        if norm <= tol:
            return Newton("converged", f"residual {norm:.3g} after {i} iterations", it, norm,
                          i, ev)
        assert ev.jacobian is not None
        dx = np.linalg.lstsq(ev.jacobian, -ev.residual, rcond=None)[0]
        lam, accepted = 1.0, False
        while lam >= 2.0**-12:
            trial = it.step(prob, lam * dx)
            tev = evaluate(prob, trial)
            if tev.ok:
                tnorm = float(np.abs(tev.residual).max())
                if tnorm < (1 - 1e-4 * lam) * norm:
                    accepted = True
                    break
            lam /= 2
        if not accepted:
            if norm <= 1e-9:
                return Newton("converged", f"residual {norm:.3g} (rounding floor) after {i}"
                              " iterations", it, norm, i, ev)
            return Newton("line-search", f"no step decreased the residual {norm:.3g}: no"
                          " equilibrium near the guess", it, norm, i, ev)
        it, ev, norm = trial, tev, tnorm
    if norm <= tol or norm <= 1e-9:
        return Newton("converged", f"residual {norm:.3g} after {max_iterations} iterations",
                      it, norm, max_iterations, ev)
    return Newton("max-iterations", f"residual {norm:.3g} after {max_iterations}"
                  " iterations", it, norm, max_iterations, ev)


def propagate(prob: Problem, nu: np.ndarray, mu0: np.ndarray) -> Iterate | None:
    """The iterate of an initial-value solution from ``(nu, mu0)``: each node where the
    previous segment ends (None when an integration fails)."""
    kk = prob.n_segments
    rho = np.zeros((kk, 3))
    frames = np.tile(np.eye(3), (kk, 1, 1))
    mu = np.zeros((kk, 3))
    mu[0] = mu0
    it = Iterate(np.asarray(nu, dtype=float), rho, frames, mu)
    for k in range(kk - 1):
        oc, states = run_segment(prob, it, k)
        if oc != "ok" or not np.isfinite(states).all():
            return None
        r_end, f_end, m_end, _ = transfer(prob, it, k, states[0])
        rho[k + 1] = r_end
        # re-orthonormalise against the integration's drift before using it as a node
        u, _, vt = np.linalg.svd(f_end)
        frames[k + 1] = u @ vt
        mu[k + 1] = m_end
        it = replace(it, rho=rho, frames=frames, mu=mu)
    return it
