"""Hamilton's equations of the rod as heyoka expressions of runtime parameters.

Every number (momenta, force, strobe frequency, profile coefficients) is a runtime parameter,
so one compiled integrator serves any sweep. Parameter layout: ``par[0] = p_psi``,
``par[1] = p_phi``, ``par[2] = force``, ``par[3] = strobe angular frequency``,
``par[4:] = profile values``, then (the "shape" kind only) the scale ``1/length`` and
``1/Gamma0``.

Kinds of system:

* ``"map"``: ``(theta, P_theta)``, what the strobe map needs;
* ``"shape"``: also psi, the centreline x, y, z (scaled, see `rhs`), ``W``, the integral
  of ``dH/ds`` (``K = H - W`` is conserved), and phi (scaled), the twist angle;
* ``"var"``: the map system with its first-order variational equations (the 2x2 Jacobian of
  the flow), from ``heyoka.var_ode_sys``;
* ``"tangent"``: the map system with one tangent vector ``v' = J(s) v``: the first column of
  the ``"var"`` system, which by linearity carries any initial vector;
* ``"param-var"``: the map system in the phase ``sigma = omega s`` (`scaled_rhs`), with its
  variational equations of a given order in ``theta``, ``P_theta`` and chosen runtime
  parameters (what continuation in a rod parameter and the bifurcation loci need).
"""

from __future__ import annotations

from typing import Any, Literal

import heyoka as hy

__all__ = ["KINDS", "N_FIXED_PARS", "Kind", "dimension", "n_profile_values", "pole_terms",
           "rhs", "scaled_rhs", "system"]

Kind = Literal["map", "shape", "var", "tangent", "param-var"]
KINDS: tuple[Kind, ...] = ("map", "shape", "var", "tangent", "param-var")
N_FIXED_PARS = 4
_DIMENSION = {"map": 2, "shape": 8, "var": 6, "tangent": 4}


def dimension(kind: Kind) -> int:
    """Number of state variables of a kind of system (not fixed for "param-var")."""
    return _DIMENSION[kind]


def n_profile_values(structure: tuple[Any, ...]) -> int:
    """Runtime parameters a profile of this structure reads."""
    if structure[0] in ("none", "cosine"):
        return 0 if structure[0] == "none" else 2
    return 2 + 2 * structure[1]  # omega, the coefficients, the amplitude


def _profile_expressions(structure: tuple[Any, ...], s: Any) -> tuple[Any, Any]:
    if structure[0] == "none":
        return hy.expression(1.0), hy.expression(0.0)
    from .profiles import CosineModulus, FourierModulus

    proto: Any = (CosineModulus(alpha=0.0, omega=1.0) if structure[0] == "cosine"
                  else FourierModulus(omega=1.0, cos_coeffs=(0.0,) * structure[1]))
    pars = [hy.par[N_FIXED_PARS + i] for i in range(n_profile_values(structure))]
    return proto.expressions(pars, s)


def pole_terms(a: Any, b: Any, c: Any, s_: Any, pole: int) -> tuple[Any, Any, Any]:
    """``(E psi', the wall force E (P_theta' - F s_), the bending term E (H - P^2/2E - F c))``
    with the 0/0 at a regular pole removed; for heyoka expressions and numpy arrays alike.

    ``pole = 0``: ``(a - b c)/s_^2, (a - b c)(b - a c)/s_^3, (a - b c)^2/(2 s_^2)``;
    ``pole = +1`` (a = b): ``a/(1 + c), a^2 s_/(1 + c)^2, a^2 (1 - c)/(2 (1 + c))``;
    ``pole = -1`` (a = -b): ``a/(1 - c), -a^2 s_/(1 - c)^2, a^2 (1 + c)/(2 (1 - c))``.
    """
    if pole == 0:
        q = a - b * c
        return q / s_**2, q * (b - a * c) / s_**3, q**2 / (2 * s_**2)
    if pole == 1:
        return a / (1 + c), a**2 * s_ / (1 + c) ** 2, a**2 * (1 - c) / (2 * (1 + c))
    return a / (1 - c), -(a**2) * s_ / (1 - c) ** 2, a**2 * (1 + c) / (2 * (1 - c))


def rhs(structure: tuple[Any, ...], pole: int, kind: Literal["map", "shape"]
        ) -> list[tuple[Any, Any]]:
    """The plain ODE system as (variable, right-hand side) pairs.

    Notes
    -----
    With ``a = p_psi``, ``b = p_phi``, ``c = cos theta``, ``s_ = sin theta``::

        theta' = p / E,  p' = F s_ - (a - b c)(b - a c)/(E s_^3),  psi' = (a - b c)/(E s_^2)
        x' = (s_ cos psi, s_ sin psi, c),  W' = dH/ds = -(E'/E^2)(p^2/2 + (a - b c)^2/(2 s_^2))
        phi' = b / Gamma0 - c psi'   (the twist angle; mu = 1, see `kirchtaylor.Orbit`)

    For ``a = b`` (pole = +1) the 0/0 at theta = 0 is removed exactly:
    ``(a - b c)/s_^2 = a/(1 + c)`` and ``(a - b c)(b - a c)/s_^3 = a^2 s_/(1 + c)^2``; for
    ``a = -b`` (pole = -1) likewise with ``1 - c`` and the opposite sign.
    """
    th, p = hy.make_vars("theta", "p_theta")
    a, b, force = hy.par[0], hy.par[1], hy.par[2]
    e, de = _profile_expressions(structure, hy.time)
    c, s_ = hy.cos(th), hy.sin(th)
    psi_rate_e, wall, bend = pole_terms(a, b, c, s_, pole)
    inv_e = 1.0 / e
    sys = [(th, p * inv_e), (p, force * s_ - wall * inv_e)]
    if kind == "shape":
        # NOTE: heyoka's error control is relative to the largest state component, and psi,
        # x, y, z grow like s: unscaled, they would loosen the tolerance on theta and P_theta
        # by the length of the rod. They are integrated as c psi, c x, c y, c z with the
        # runtime parameter c = 1/length (the parameter after the profile's), which keeps
        # them O(1); phi, which grows like s too, likewise.
        scale = hy.par[N_FIXED_PARS + n_profile_values(structure)]
        psi_c, x, y, z, w, phi_c = hy.make_vars("psi_c", "x_c", "y_c", "z_c", "W", "phi_c")
        psi = psi_c / scale
        inv_gamma0 = hy.par[N_FIXED_PARS + n_profile_values(structure) + 1]
        sys += [
            (psi_c, scale * psi_rate_e * inv_e),
            (x, scale * s_ * hy.cos(psi)),
            (y, scale * s_ * hy.sin(psi)),
            (z, scale * c),
            (w, -de * inv_e**2 * (p**2 / 2 + bend)),
            (phi_c, scale * (b * inv_gamma0 - c * psi_rate_e * inv_e)),
        ]
    return sys


def scaled_rhs(structure: tuple[Any, ...], pole: int) -> list[tuple[Any, Any]]:
    """Hamilton's equations in the phase ``sigma = omega s`` (``omega = par[3]``).

    ``dtheta/dsigma = P/(omega E)``, ``dP/dsigma = (F sin theta - wall/E)/omega`` with ``E``
    the profile at unit frequency evaluated at sigma (its frequency slot is the constant 1),
    so a period always ends at ``sigma = 2 pi`` and omega enters as a plain parameter (the
    variational equations can differentiate with respect to it).
    """
    if structure[0] == "none":
        raise ValueError("a homogeneous rod has no frequency")
    th, p = hy.make_vars("theta", "p_theta")
    a, b, force, omega = hy.par[0], hy.par[1], hy.par[2], hy.par[3]
    from .profiles import CosineModulus, FourierModulus

    proto: Any = (CosineModulus(alpha=0.0, omega=1.0) if structure[0] == "cosine"
                  else FourierModulus(omega=1.0, cos_coeffs=(0.0,) * structure[1]))
    n_vals = n_profile_values(structure)
    pars = [hy.expression(1.0)] + [hy.par[N_FIXED_PARS + i] for i in range(1, n_vals)]
    e, _ = proto.expressions(pars, hy.time)
    _, wall, _ = pole_terms(a, b, hy.cos(th), hy.sin(th), pole)
    inv = 1.0 / omega
    return [(th, p * inv / e), (p, (force * hy.sin(th) - wall / e) * inv)]


def system(structure: tuple[Any, ...], pole: int, kind: Kind,
           var_pars: tuple[int, ...] = (), var_order: int = 1) -> Any:
    """What heyoka integrates for ``kind``: a list of (variable, rhs) pairs, or a
    ``heyoka.var_ode_sys`` for ``"var"`` and ``"param-var"`` (the latter of order
    ``var_order`` in theta, P_theta and the runtime parameters ``var_pars``).

    State layout of ``"var"``: ``theta, P_theta, dtheta/dtheta0, dtheta/dP0, dP/dtheta0,
    dP/dP0``; of ``"tangent"``: ``theta, P_theta, v_theta, v_P``; of ``"param-var"``:
    heyoka's (``get_mindex`` names each component).
    """
    if kind in ("map", "shape"):
        return rhs(structure, pole, kind)
    if kind == "param-var":
        sys = scaled_rhs(structure, pole)
        args = [sys[0][0], sys[1][0], *[hy.par[i] for i in var_pars]]
        return hy.var_ode_sys(sys, args, order=var_order)
    var = hy.var_ode_sys(rhs(structure, pole, "map"), hy.var_args.vars, order=1)
    if kind == "var":
        return var
    # the equations of the first column, (dtheta/dtheta0, dP/dtheta0), are closed and linear
    # in it: the same equations carry any tangent vector
    eqs = var.sys
    return [eqs[0], eqs[1], eqs[2], eqs[4]]
