"""The rod: mechanical parameters plus a stiffness profile, and the homogeneous reference."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache
from typing import Literal

from .. import homogeneous
from .._checks import check_choice, check_instance, check_positive
from .params import RodParameters
from .profiles import CosineModulus, FourierModulus, Modulus

__all__ = ["READINGS", "Rod"]

#: How ``omega_ratio`` turns into omega. "frequency": omega0 = sqrt(V''(theta0)), the
#: small-oscillation angular frequency (the reading that reproduces the paper, see
#: validation/omega0_reading.py). "eq5": the paper's eq. (5) taken literally, which is
#: V''(theta0) itself, the square of that frequency.
READINGS = ("frequency", "eq5")
"""How ``omega_ratio`` becomes omega: "frequency" (omega0 = sqrt(V''(theta0)), the default)
or "eq5" (omega0 = V''(theta0), the paper's eq. (5) as printed)."""
Reading = Literal["frequency", "eq5"]


@dataclass(frozen=True)
class Rod:
    """A Kirchhoff rod: constants, and how the Young's modulus varies along it.

    Parameters
    ----------
    params : RodParameters
        Momenta, force and Gamma0 (defaults: the paper's).
    modulus : CosineModulus or FourierModulus or None
        The profile E(s); None means homogeneous (E = 1).

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.6, alpha=0.1)
    >>> round(rod.omega_ratio, 12)
    0.6
    """

    params: RodParameters = field(default_factory=RodParameters)
    modulus: Modulus | None = None

    def __post_init__(self) -> None:
        # a wrong type is a TypeError (DESIGN.md); BadTypeError is a ValueError too, as the
        # message was before 0.2
        check_instance("params", self.params, RodParameters, "a RodParameters")
        if self.modulus is not None:
            check_instance("modulus", self.modulus, (CosineModulus, FourierModulus),
                           "a CosineModulus, a FourierModulus or None")

    @classmethod
    def paper(
        cls,
        omega_ratio: float = 0.6,
        alpha: float = 0.1,
        *,
        params: RodParameters | None = None,
        reading: Reading = "frequency",
    ) -> Rod:
        """The paper's setting: ``E(s) = 1 + alpha cos(omega s)``, ``omega = omega_ratio *
        omega0`` under ``reading`` (see `READINGS`)."""
        p = RodParameters() if params is None else check_instance(
            "params", params, RodParameters, "a RodParameters or None")
        ratio = check_positive("omega_ratio", omega_ratio)
        w0 = _reference_omega(p, check_choice("reading", reading, READINGS))
        return cls(p, CosineModulus(alpha=alpha, omega=ratio * w0))

    @cached_property
    def theta0(self) -> float:
        """Helix angle of the homogeneous rod with these constants (minimum of V)."""
        return _theta0(self.params)

    @cached_property
    def omega0(self) -> float:
        """Small-oscillation frequency sqrt(V''(theta0)) of the homogeneous rod."""
        return _reference_omega(self.params, "frequency")

    @property
    def omega(self) -> float | None:
        """The profile's angular frequency; None for a homogeneous rod."""
        return None if self.modulus is None else self.modulus.omega

    @property
    def omega_ratio(self) -> float | None:
        """``omega / omega0`` with omega0 = sqrt(V''(theta0)), whatever reading built the
        rod (``Rod.paper(0.6, reading="eq5").omega_ratio`` is about 0.12); None for a
        homogeneous rod."""
        return None if self.modulus is None else self.modulus.omega / self.omega0

    @property
    def period(self) -> float | None:
        """The profile's period ``2 pi / omega``; None for a homogeneous rod."""
        return None if self.modulus is None else self.modulus.period

    @property
    def is_even(self) -> bool:
        """E(-s) = E(s): the strobe map is reversible (symmetric periodic orbits exist)."""
        return self.modulus is None or self.modulus.is_even

    def with_omega_ratio(self, omega_ratio: float, *, reading: Reading = "frequency") -> Rod:
        """The same rod with the profile's frequency set to ``omega_ratio * omega0``."""
        if self.modulus is None:
            raise ValueError("a homogeneous rod has no frequency to set")
        w = check_positive("omega_ratio", omega_ratio) * _reference_omega(
            self.params, check_choice("reading", reading, READINGS))
        return replace(self, modulus=replace(self.modulus, omega=w))

    def with_alpha(self, alpha: float) -> Rod:
        """The same rod with the cosine profile's amplitude set to ``alpha``."""
        if not isinstance(self.modulus, CosineModulus):
            raise ValueError("with_alpha needs a CosineModulus profile")
        return replace(self, modulus=replace(self.modulus, alpha=alpha))

    def describe(self) -> str:
        """One line: the constants and the profile."""
        p = self.params
        prof = "E(s) = 1" if self.modulus is None else self.modulus.describe()
        text = f"p_psi={p.p_psi:g}, p_phi={p.p_phi:g}, force={p.force:.8g}, {prof}"
        if self.modulus is not None:
            text += f" (omega/omega0 = {self.omega_ratio:.6g})"
        return text


# NOTE: the closed forms depend on the constants only and cost ~12 ms of mpmath each (a
# quartic's roots at 30 digits); a sweep over alpha or omega builds hundreds of rods with
# the same constants (the chart's shading alone: 333), so the floats are kept per constants.
@lru_cache(maxsize=1024)
def _theta0(params: RodParameters) -> float:
    return float(homogeneous.theta0(params))


@lru_cache(maxsize=1024)
def _reference_omega(params: RodParameters, reading: str) -> float:
    if reading == "frequency":
        return float(homogeneous.omega0(params))
    if reading == "eq5":
        return float(homogeneous.omega0_eq5(params))
    check_choice("reading", reading, READINGS)
    raise AssertionError("unreachable")  # pragma: no cover
