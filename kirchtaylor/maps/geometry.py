"""Geometry along a rod from its Euler angles: curvature, torsion, twist, writhe, the
material frame (numpy arrays in, numpy arrays out; no integration here).

Conventions: the tangent is ``d3 = (sin theta cos psi, sin theta sin psi, cos theta)`` (the
paper's eq. 7) with ``e3`` along the force; the material frame is ``R = Rz(psi) Ry(theta)
Rz(phi)`` applied to the fixed frame, so ``d1 = R e1``, ``d2 = R e2``, ``d3 = R e3``, and
its twist density (the rotation rate about d3) is ``u3 = phi' + psi' cos theta``.

Writhe: Fuller's formula relative to a straight reference that points the way the rod
advances, ``sigma e3`` with ``sigma = sign(z_end - z_start)`` (``sigma = -1`` for the
paper's helix, theta0 > pi/2),
``2 pi Wr = sigma integral psi' (1 - sigma cos theta) ds``. Why Fuller's rather than the
Gauss double integral of the open centreline: the rod is an open piece whose ends are held
along the force (the setting of the linking-number argument the paper adopts from
magnetic-tweezer work, where Lk counts the turns of the end frame about the axis); with this
writhe ``Lk = Tw + Wr = (sigma Delta psi + Delta phi)/2 pi`` holds exactly along the rod, the
writhe is additive (a density one can plot), and it costs O(m) instead of O(m^2).

Why the direction of advance: the reference is the straight rod the piece is deformed from,
and the writhe of a helix must come out as ``(1 - cos gamma)`` per turn with the sign of its
handedness, gamma the angle between the tangent and the direction of advance. With the
reference pointing backwards (``+e3`` for a rod going down the axis) Fuller's formula counts
``(1 + cos gamma)`` per turn with the wrong sign: the two references differ by
``Delta psi / pi``, two turns of writhe per turn of the helix, the ambiguity of Fuller's
formula when the tangent path is carried over the antipode of the reference.

End correction: the Gauss double integral of the open piece is not Fuller's writhe; it grows
at the same rate along a helix, but it leaves out the crossings between the piece and the
straight ends that would close it along the axis, so the two differ by an end term that is
bounded in the length (for the paper's helix 0.387 turns at 200 units of arc length,
0.409 at 2000, levelling off; see validation/results/rod_geometry.md, which compares the
two).
Fuller's formula needs the tangent never to point against the reference (theta = pi for
``sigma = 1``, theta = 0 for ``sigma = -1``): the potential wall excludes both for
``|P_psi| != |P_phi|``, and the regularised poles (``P_psi = +-P_phi``) leave the integrand
finite at the pole they regularise.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["accumulated_twist", "advance_sign", "curvature", "last", "material_frame",
           "torsion", "twist_density", "writhe_along"]


def _modulus(rod: Any, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``E(s)`` and ``E'(s)`` as float arrays."""
    if rod.modulus is None:
        return np.ones_like(s), np.zeros_like(s)
    return np.asarray(rod.modulus(s), dtype=float), np.asarray(rod.modulus.derivative(s),
                                                               dtype=float)


def _rates(rod: Any, s: Any, theta: Any, p_theta: Any) -> tuple[np.ndarray, ...]:
    """``(theta', theta'', psi', psi'')`` from Hamilton's equations, exactly (no finite
    differences): ``theta' = P/E``, ``P' = F sin - wall/E``, ``psi' = g(theta)/E`` with
    ``g = (a - b c)/sin^2`` (or its regularised form at a pole)."""
    if rod is None:
        raise ValueError("this orbit carries no rod, so its geometry cannot be evaluated")
    s, th, p = (np.asarray(v, dtype=float) for v in (s, theta, p_theta))
    a, b, force = rod.params.p_psi, rod.params.p_phi, rod.params.force
    e, de = _modulus(rod, s)
    c, sn = np.cos(th), np.sin(th)
    pole = rod.params.pole
    if pole == 0:
        q = a - b * c
        g, wall, dg = q / sn**2, q * (b - a * c) / sn**3, (b * sn**2 - 2 * q * c) / sn**3
    elif pole == 1:
        g, wall, dg = a / (1 + c), a**2 * sn / (1 + c) ** 2, a * sn / (1 + c) ** 2
    else:
        g, wall, dg = a / (1 - c), -(a**2) * sn / (1 - c) ** 2, -a * sn / (1 - c) ** 2
    th1 = p / e
    th2 = (force * sn - wall / e) / e - p * de / e**2
    psi1 = g / e
    psi2 = dg * th1 / e - g * de / e**2
    return th1, th2, psi1, psi2


def curvature(rod: Any, s: Any, theta: Any, p_theta: Any) -> np.ndarray:
    """Curvature ``|d3'| = sqrt(theta'^2 + psi'^2 sin^2 theta)``, shape (m,).

    Examples
    --------
    >>> import kirchtaylor as kt
    >>> rod = kt.Rod(kt.RodParameters())
    >>> k = curvature(rod, [0.0], [rod.theta0], [0.0])
    >>> bool(abs(k[0] - float(kt.homogeneous.helix(rod.params).curvature)) < 1e-12)
    True
    """
    th1, _, psi1, _ = _rates(rod, s, theta, p_theta)
    return np.sqrt(th1**2 + (psi1 * np.sin(np.asarray(theta, dtype=float))) ** 2)


def torsion(rod: Any, s: Any, theta: Any, p_theta: Any) -> np.ndarray:
    """Frenet torsion ``(x' x x'') . x''' / |x' x x''|^2``, shape (m,); NaN where the
    curvature vanishes.

    Notes
    -----
    In the frame ``(d3, e_theta, e_psi)`` the tangent's derivatives are
    ``d3' = (0, theta', psi' s)`` and
    ``d3'' = (-theta'^2 - psi'^2 s^2, theta'' - psi'^2 s c, 2 theta' psi' c + psi'' s)``
    (``s = sin theta``, ``c = cos theta``), so
    ``tau = [theta' (2 theta' psi' c + psi'' s) - psi' s (theta'' - psi'^2 s c)] / kappa^2``,
    which is ``psi' cos theta`` on a helix (positive: right-handed).
    """
    th1, th2, psi1, psi2 = _rates(rod, s, theta, p_theta)
    th = np.asarray(theta, dtype=float)
    c, sn = np.cos(th), np.sin(th)
    k2 = th1**2 + (psi1 * sn) ** 2
    num = th1 * (2 * th1 * psi1 * c + psi2 * sn) - psi1 * sn * (th2 - psi1**2 * sn * c)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(k2 > 0, num / np.where(k2 > 0, k2, 1.0), np.nan)


def twist_density(rod: Any, s: Any) -> np.ndarray:
    """``u3 = phi' + psi' cos theta = P_phi/(Gamma0 mu)`` with ``mu = 1``, shape (m,).

    The phi equation makes the twist density constant along the rod whatever E(s) does.
    """
    return np.full(np.shape(s), rod.params.p_phi / rod.params.gamma0)


def accumulated_twist(rod: Any, s: Any) -> np.ndarray:
    """``integral_{s0}^s u3 ds`` (rad), shape (m,)."""
    s = np.asarray(s, dtype=float)
    return twist_density(rod, s) * (s - (s[0] if s.size else 0.0))


def advance_sign(xyz: Any) -> int:
    """``sigma = sign(z_end - z_start)`` of a centreline, shape (m, 3): +1 when the piece
    advances along ``e3``, -1 along ``-e3`` (+1 for a piece that does not advance)."""
    x = np.asarray(xyz, dtype=float)
    if x.shape[0] < 2:
        return 1
    return -1 if x[-1, 2] < x[0, 2] else 1


def writhe_along(rod: Any, s: Any, psi: Any, phi: Any, sigma: int = 1) -> np.ndarray:
    """Fuller's writhe relative to the straight reference ``sigma e3`` from the first sample
    to each one (turns), shape (m,); ``sigma`` from `advance_sign`.

    Notes
    -----
    ``2 pi Wr(s) = sigma integral psi' (1 - sigma cos theta) ds
    = sigma Delta psi + Delta phi - 2 pi Tw(s)``, since ``phi' = u3 - psi' cos theta``: taken
    from the integrated angles, so it is as accurate as the orbit (no quadrature of samples).
    On a helix of angle gamma to its direction of advance this is ``(1 - cos gamma)`` per
    turn of psi, with the sign of the handedness.
    """
    if sigma not in (1, -1):
        raise ValueError(f"sigma must be 1 or -1, but it is {sigma!r}")
    psi, phi = (np.asarray(v, dtype=float) for v in (psi, phi))
    if psi.size == 0:
        return psi
    return (sigma * (psi - psi[0]) + phi - phi[0] - accumulated_twist(rod, s)) / (2 * math.pi)


def last(values: np.ndarray) -> float:
    """The last value of an accumulated quantity; NaN for an empty orbit."""
    return float(values[-1]) if np.size(values) else math.nan


def material_frame(theta: Any, psi: Any, phi: Any) -> np.ndarray:
    """``(d1, d2, d3)`` per sample, shape (m, 3, 3) (``frame[:, 0]`` is d1)."""
    th, ps, ph = (np.asarray(v, dtype=float) for v in (theta, psi, phi))
    ct, st, cp, sp, cf, sf = np.cos(th), np.sin(th), np.cos(ps), np.sin(ps), np.cos(ph), np.sin(ph)
    d1 = np.stack([cp * ct * cf - sp * sf, sp * ct * cf + cp * sf, -st * cf], axis=-1)
    d2 = np.stack([-cp * ct * sf - sp * cf, -sp * ct * sf + cp * cf, st * sf], axis=-1)
    d3 = np.stack([st * cp, st * sp, ct], axis=-1)
    return np.stack([d1, d2, d3], axis=1)
