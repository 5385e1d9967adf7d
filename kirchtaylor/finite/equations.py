"""The Kirchhoff rod in the director frame, one shooting segment scaled to unit length, as a
heyoka system with its exact first-order variational equations.

Why the director frame: the Euler-angle Hamiltonian of the strobe maps has poles at
``theta = 0, pi`` (the tangent along the force axis), which a finite rod crosses freely (a
straight rod under tension sits on one). Integrating the directors ``d1``, ``d3`` themselves
(``d2 = d3 x d1``) has no coordinate singularity at all; the cost is that orthonormality is
an invariant kept only to the integrator's accuracy (`frame_defect` measures it).

Equations (lab frame; ``n`` the contact force exerted on ``[0, s]`` by ``(s, L]``, constant
without distributed loads; ``m`` the contact moment; ``B = E(s)``, ``C = Gamma0`` with
``mu = 1``)::

    r' = d3,  d_i' = u x d_i,  m' = n x d3,
    u = m / B + (1/C - 1/B) (m . d3) d3     (the Darboux vector: kappa_1 d1 + kappa_2 d2
                                             + kappa_3 d3 with m = B kappa_perp + C kappa_3 d3)

A segment ``[s_k, s_k + h]`` is integrated in the variable ``sigma = (s - s_k)/h`` in
``[0, 1]`` with ``rho = r/h``, ``mu = h m``, ``nu = h^2 n``, so that every component is
O(1) for a segment of a few bending lengths (heyoka's error control is relative to the
largest component of the state, variational ones included)::

    rho' = d3,  d_i' = (mu / B + (1/C - 1/B)(mu . d3) d3) x d_i,  mu' = nu x d3,

``B = E(s_k + h sigma)``. Runtime parameters: ``par[0:3] = nu``, ``par[3] = 1/C``,
``par[4] = s_k``, ``par[5] = h``, then the profile's values (`Modulus.values`).
State: ``rho (3), d1 (3), d3 (3), mu (3)``, then the 12 x 6 Jacobian with respect to
``mu(0)`` and ``nu`` (heyoka's ``var_ode_sys`` order 1, row-major as heyoka lays it out).
"""

from __future__ import annotations

from typing import Any

import heyoka as hy
import numpy as np

from ..engine.compiled import cached

__all__ = ["N_PARS_FIXED", "N_STATE", "N_VAR", "integrator", "pack", "segment_pars"]

N_STATE = 12
N_VAR = 6  # mu(0) (3) and nu (3)
N_PARS_FIXED = 6


def _profile(structure: tuple[Any, ...], s: Any) -> Any:
    if structure[0] == "none":
        return hy.expression(1.0)
    from ..model.profiles import CosineModulus, FourierModulus

    proto: Any = (CosineModulus(alpha=0.0, omega=1.0) if structure[0] == "cosine"
                  else FourierModulus(omega=1.0, cos_coeffs=(0.0,) * structure[1]))
    n_vals = 2 if structure[0] == "cosine" else 1 + 2 * structure[1]
    pars = [hy.par[N_PARS_FIXED + i] for i in range(n_vals)]
    e, _ = proto.expressions(pars, s)
    return e


def _cross(a: list[Any], b: list[Any]) -> list[Any]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def system(structure: tuple[Any, ...]) -> Any:
    """The scaled segment system and its variational equations (a ``heyoka.var_ode_sys``)."""
    rho = list(hy.make_vars("rx", "ry", "rz"))
    d1 = list(hy.make_vars("d1x", "d1y", "d1z"))
    d3 = list(hy.make_vars("d3x", "d3y", "d3z"))
    mu = list(hy.make_vars("mx", "my", "mz"))
    nu = [hy.par[0], hy.par[1], hy.par[2]]
    inv_c, s_k, h = hy.par[3], hy.par[4], hy.par[5]
    inv_b = 1.0 / _profile(structure, s_k + h * hy.time)
    md3 = mu[0] * d3[0] + mu[1] * d3[1] + mu[2] * d3[2]
    u = [mu[i] * inv_b + (inv_c - inv_b) * md3 * d3[i] for i in range(3)]
    rhs = (d3 + _cross(u, d1) + _cross(u, d3) + _cross(nu, d3))
    lhs = rho + d1 + d3 + mu
    sys = list(zip(lhs, rhs, strict=True))
    return hy.var_ode_sys(sys, mu + nu, order=1)


def integrator(structure: tuple[Any, ...], tol: float | None = None) -> Any:
    """This thread's integrator of the segment system for a profile structure (compiled
    once per process, in the engine's one cache `kirchtaylor.engine.compiled.cached`;
    compact mode).

    # NOTE: compact mode: the 84-equation system compiles in about a second that way and
    # its Taylor step is what a shooting iteration repeats a few times only, so the faster
    # stepping of the full mode would not pay for its compilation (measured in
    # benchmarks/bvp_peer.py).
    """
    return cached(("finite-segment", structure, tol), lambda: _build(structure, tol))


def _build(structure: tuple[Any, ...], tol: float | None) -> Any:
    kw: dict[str, Any] = {"compact_mode": True}
    if tol is not None:
        kw["tol"] = tol
    sys = system(structure)
    # heyoka wants exactly as many values as the system reads (a homogeneous rod never
    # reads s_k and h)
    used = hy.get_params([r for _, r in sys.sys])
    n_pars = 1 + max(int(str(q)[1:]) for q in used)
    state = np.zeros(N_STATE)
    state[[3, 8]] = 1.0
    return hy.taylor_adaptive(sys, state, pars=np.ones(n_pars), **kw)


def segment_pars(nu: Any, inv_c: float, s_k: float, h: float,
                 profile_values: tuple[float, ...], n: int) -> np.ndarray:
    """The runtime parameters of one segment (the first ``n``: ``len(ta.pars)``)."""
    return np.array([*nu, inv_c, s_k, h, *profile_values], dtype=float)[:n]


def pack(mu0: np.ndarray) -> np.ndarray:
    """The initial state of a segment in its own frame: ``rho = 0``, ``d1 = e1``,
    ``d3 = e3``, ``mu = mu0``, and the variational part at its initial value."""
    x = np.zeros(N_STATE + N_STATE * N_VAR)
    x[3] = x[11 - 3] = 1.0  # d1 = e1 (index 3), d3 = e3 (index 8)
    x[9:12] = mu0
    jac = np.zeros((N_STATE, N_VAR))
    jac[9, 0] = jac[10, 1] = jac[11, 2] = 1.0
    x[N_STATE:] = jac.ravel()
    return x
