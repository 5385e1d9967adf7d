"""Mechanical parameters of a rod: the two conserved momenta, the axial force, Gamma0.

This is the first stage; it imports only the shared validators.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._checks import check_finite

__all__ = ["PAPER_THETA0", "RodParameters", "helix_force"]

PAPER_THETA0 = 2.043
"""The helix angle printed in the paper's Appendix (theta0 ~ 2.043 rad)."""
_PAPER_P_PSI = 0.086
_PAPER_P_PHI = 0.043
_MAX_MAGNITUDE = 1e100


def helix_force(p_psi: float, p_phi: float, theta: float) -> float:
    """Scaled axial force for which ``theta`` is a critical point of V.

    From ``V'(theta) = 0``: ``F = (a - b cos) (b - a cos) / sin^4`` with ``a = p_psi`` and
    ``b = p_phi``. Plain floats; `kirchtaylor.homogeneous.force_for_theta0` is the
    arbitrary-precision version that also checks the point is a minimum.

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        If an argument is not finite, or ``sin(theta) = 0`` (no force puts a helix on a
        pole), or the force is not finite (theta too close to a pole).
    """
    a, b = check_finite("p_psi", p_psi), check_finite("p_phi", p_phi)
    t = check_finite("theta", theta)
    c, s = math.cos(t), math.sin(t)
    if s == 0:
        raise ValueError(f"theta must not be a multiple of pi (a pole, sin(theta) = 0), but"
                         f" it is {theta!r}")
    try:
        f = (a - b * c) * (b - a * c) / s**4
    except (OverflowError, ZeroDivisionError):
        f = math.inf
    if not math.isfinite(f):
        raise ValueError(f"the force (a - b cos)(b - a cos)/sin^4 overflows for p_psi ="
                         f" {p_psi!r}, p_phi = {p_phi!r}, theta = {theta!r}")
    return f


@dataclass(frozen=True)
class RodParameters:
    """Constants of a Kirchhoff rod with circular cross section, in the paper's scaled units.

    Parameters
    ----------
    p_psi : float
        ``P_psi``, the e3 component of the moment (conserved). Paper: 0.086.
    p_phi : float
        ``P_phi``, the twisting moment (conserved). Paper: 0.043.
    force : float
        Scaled axial force ``F`` (``F > 0`` compresses). The paper quotes "20 pN" without the
        conversion factor; the default is *inferred* from the Appendix: the force that makes
        ``theta0 = 2.043`` a minimum of V for the momenta above,
        ``F = (a - b cos t0)(b - a cos t0)/sin^4 t0 ~ 0.013780``.
    gamma0 : float
        Twist-to-bend stiffness ratio ``Gamma0`` (2/3 to 1 for real materials; it does not
        affect the centreline). Must be positive.

    Raises
    ------
    ValueError
        If a field is not finite or larger than 1e100 in magnitude, if ``gamma0 <= 0``, or
        if V has no helix minimum inside ``(0, pi)``. For ``|p_psi| != |p_phi|`` V diverges
        at both poles, so a minimum always exists. For ``p_psi = p_phi = M`` a helix exists
        only when ``0 < M^2 < 4 F`` (for ``p_psi = -p_phi``, ``0 < M^2 < -4 F``); otherwise
        the straight rod is the only equilibrium.

    Examples
    --------
    >>> p = RodParameters()
    >>> round(p.force, 6)
    0.01378
    """

    p_psi: float = _PAPER_P_PSI
    p_phi: float = _PAPER_P_PHI
    force: float = helix_force(_PAPER_P_PSI, _PAPER_P_PHI, PAPER_THETA0)
    gamma0: float = 1.0

    def __post_init__(self) -> None:
        for name in ("p_psi", "p_phi", "force", "gamma0"):
            v = check_finite(name, getattr(self, name))
            # NOTE: the double-precision energy squares these (p_psi**2 overflows at 1e154);
            # in the scaled units the paper's values are ~0.01-0.1, so 1e100 bounds nothing
            # physical.
            if name != "gamma0" and abs(v) > _MAX_MAGNITUDE:
                raise ValueError(f"{name} must have |{name}| <= {_MAX_MAGNITUDE:g} (scaled"
                                 f" units), but it is {v!r} instead")
            object.__setattr__(self, name, v)
        if self.gamma0 <= 0:
            raise ValueError(f"gamma0 must be positive, but it is {self.gamma0!r} instead")
        if self.degenerate:
            # theta -> pi - theta maps p_phi -> -p_phi and force -> -force, so the pole
            # theta = pi (p_psi = -p_phi) needs a tension where theta = 0 needs a compression.
            m2, f = self.p_psi**2, self.pole * self.force
            if not 0 < m2 < 4 * f:
                sign = "" if self.pole > 0 else "-"
                raise ValueError(
                    f"with p_psi = {self.p_psi!r}, p_phi = {self.p_phi!r} and force ="
                    f" {self.force!r} there is no helix minimum (it needs 0 < p_psi**2 <"
                    f" {sign}4*force); only the straight rod is an equilibrium"
                )

    @property
    def degenerate(self) -> bool:
        """True when ``|p_psi| = |p_phi|``: a pole of the sphere is a removable singularity."""
        return abs(self.p_psi) == abs(self.p_phi)

    @property
    def pole(self) -> int:
        """Which pole is regular: +1 for ``p_psi = p_phi`` (theta = 0), -1 for
        ``p_psi = -p_phi`` (theta = pi), 0 when neither is (``|p_psi| != |p_phi|``)."""
        if not self.degenerate:
            return 0
        return 1 if self.p_psi == self.p_phi else -1

    def replace(self, **changes: float) -> RodParameters:
        """A copy with some fields changed (validated again)."""
        fields = {k: getattr(self, k) for k in ("p_psi", "p_phi", "force", "gamma0")}
        fields.update(changes)
        return RodParameters(**fields)
