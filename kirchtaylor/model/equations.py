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

__all__ = ["KINDS", "N_FIXED_PARS", "OSCILLATOR_KINDS", "Kind", "dimension",
           "first_oscillator_par", "n_profile_values", "oscillator_pars", "oscillator_state",
           "pole_terms", "rhs", "scaled_rhs", "system"]

Kind = Literal["map", "shape", "var", "tangent", "param-var"]
KINDS: tuple[Kind, ...] = ("map", "shape", "var", "tangent", "param-var")
N_FIXED_PARS = 4
_DIMENSION = {"map": 2, "shape": 8, "var": 6, "tangent": 4}
#: Kinds of system that can carry a Fourier profile's harmonics as oscillators in the state.
OSCILLATOR_KINDS: tuple[Kind, ...] = ("map", "shape", "var", "tangent")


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


def first_oscillator_par(structure: tuple[Any, ...], kind: Kind) -> int:
    """Where the oscillators' frequencies start among the runtime parameters: after the
    profile's values (and, for "shape", the scale and 1/Gamma0)."""
    return N_FIXED_PARS + n_profile_values(structure) + (2 if kind == "shape" else 0)


def _oscillator_terms(structure: tuple[Any, ...], kind: Kind
                      ) -> tuple[Any, Any, list[tuple[Any, Any]]]:
    """``(E, dE/ds, equations)`` of a Fourier profile carried as linear oscillators.

    Harmonic k is the pair ``u_k = A (c_k cos(k x) + d_k sin(k x))``, ``v_k = A (c_k sin(k x)
    - d_k cos(k x))``, ``x = omega s``, ``A`` the amplitude: ``u_k' = -k omega v_k``,
    ``v_k' = k omega u_k``, ``E = 1 + sum u_k``, ``E' = sum u_k'``. The frequencies
    ``-k omega`` and ``k omega`` are runtime parameters of their own (`oscillator_pars`), the
    start values come from the exact cosines (`oscillator_state`).

    # NOTE: every equation is one product of a parameter and a variable, which costs O(1)
    # per Taylor order; the Chebyshev recurrence multiplies two series per harmonic, O(order)
    # per order (benchmarks/many_harmonics.py). ``k * par`` would be decomposed into a
    # series of its own and cost a full product again, hence one parameter per frequency.
    # Scaled by their coefficients, the oscillators enter heyoka's error control at the size
    # at which they act on E.
    """
    n = structure[1]
    first = first_oscillator_par(structure, kind)
    u = [hy.expression(f"osc_u{k}") for k in range(1, n + 1)]
    v = [hy.expression(f"osc_v{k}") for k in range(1, n + 1)]
    du = [hy.par[first + k] * v[k] for k in range(n)]
    dv = [hy.par[first + n + k] * u[k] for k in range(n)]
    eqs = list(zip(u, du, strict=True)) + list(zip(v, dv, strict=True))
    return 1.0 + hy.sum(u), hy.sum(du), eqs


def oscillator_pars(pars: Any, n: int, first: int) -> Any:
    """The runtime parameters with the oscillators' frequencies ``-k omega``, then
    ``k omega`` (k = 1 .. n) appended; ``pars`` has shape (m,) or (m, lanes) with
    ``m >= first``, ``pars[N_FIXED_PARS]`` the profile's omega. Returns an array of
    ``pars``' type."""
    import numpy as np

    arr = np.asarray(pars)[:first]
    k = np.arange(1, n + 1, dtype=float).astype(arr.dtype)
    k = k.reshape((-1,) + (1,) * (arr.ndim - 1))
    kw = k * arr[N_FIXED_PARS]
    return np.concatenate([arr, -kw, kw])


def oscillator_state(pars: Any, n: int, s: Any) -> Any:
    """The oscillators' values at arc length ``s`` (scalar, or one per lane), shape (2 n,)
    or (2 n, lanes): ``u_1 .. u_n, v_1 .. v_n`` of `_oscillator_terms`, from the profile's
    values ``pars[N_FIXED_PARS:]`` (omega, the cosine and sine coefficients, the
    amplitude)."""
    import numpy as np

    arr = np.asarray(pars)
    j = N_FIXED_PARS
    omega, amp = arr[j], arr[j + 1 + 2 * n]
    c, d = arr[j + 1 : j + 1 + n], arr[j + 1 + n : j + 1 + 2 * n]
    k = np.arange(1, n + 1, dtype=float).astype(arr.dtype)
    k = k.reshape((-1,) + (1,) * (arr.ndim - 1))
    x = k * (omega * np.asarray(s, dtype=arr.dtype))
    cos_k, sin_k = np.cos(x), np.sin(x)
    return np.concatenate([amp * (c * cos_k + d * sin_k), amp * (c * sin_k - d * cos_k)])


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


def rhs(structure: tuple[Any, ...], pole: int, kind: Literal["map", "shape"],
        oscillators: bool = False) -> list[tuple[Any, Any]]:
    """The plain ODE system as (variable, right-hand side) pairs; ``oscillators``: a Fourier
    profile's harmonics are carried in the state, after the rod's variables
    (`_oscillator_terms`).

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
    extra: list[tuple[Any, Any]] = []
    if oscillators:
        e, de, extra = _oscillator_terms(structure, kind)
    else:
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
    return sys + extra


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
           var_pars: tuple[int, ...] = (), var_order: int = 1, oscillators: bool = False
           ) -> Any:
    """What heyoka integrates for ``kind``: a list of (variable, rhs) pairs, or a
    ``heyoka.var_ode_sys`` for ``"var"`` and ``"param-var"`` (the latter of order
    ``var_order`` in theta, P_theta and the runtime parameters ``var_pars``).

    State layout of ``"var"``: ``theta, P_theta, dtheta/dtheta0, dtheta/dP0, dP/dtheta0,
    dP/dP0``; of ``"tangent"``: ``theta, P_theta, v_theta, v_P``; of ``"param-var"``:
    heyoka's (``get_mindex`` names each component).

    ``oscillators`` (a Fourier profile, a kind in `OSCILLATOR_KINDS`): the harmonics are
    linear oscillators after the layout above (2 per harmonic, see `_oscillator_terms`);
    the variational equations are then written out for theta and P_theta alone (the
    oscillators do not depend on them).
    """
    if oscillators:
        if structure[0] != "fourier" or kind not in OSCILLATOR_KINDS:
            raise ValueError(f"oscillators need a Fourier profile and a kind in"
                             f" {OSCILLATOR_KINDS}, not {structure[0]!r} and {kind!r}")
        if kind in ("var", "tangent"):
            return _oscillator_var(structure, pole, kind)
    if kind in ("map", "shape"):
        return rhs(structure, pole, kind, oscillators)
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


def _oscillator_var(structure: tuple[Any, ...], pole: int, kind: Kind) -> list[tuple[Any, Any]]:
    """The "var" (or "tangent") system with the harmonics as oscillators: ``V' = J V`` with
    ``J`` the Jacobian of (theta', P_theta') in (theta, P_theta), in the layout of
    `system`, then the oscillators."""
    plain = rhs(structure, pole, "map", oscillators=True)
    (th, f_th), (p, f_p) = plain[:2]
    jac = [[hy.diff(f, x) for x in (th, p)] for f in (f_th, f_p)]
    names = ("dtheta_dtheta0", "dtheta_dp0", "dp_dtheta0", "dp_dp0")
    v = [list(hy.make_vars(*names[:2])), list(hy.make_vars(*names[2:]))]
    cols = (0, 1) if kind == "var" else (0,)
    rows = [(v[i][j], jac[i][0] * v[0][j] + jac[i][1] * v[1][j])
            for i in range(2) for j in cols]
    return plain[:2] + rows + plain[2:]
