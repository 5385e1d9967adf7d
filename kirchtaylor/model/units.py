"""Physical units: the scaled units of the Hamiltonian against nanometres and piconewtons.

The equations are written in units built from a length ``L`` and the bending stiffness ``B``
of the reference rod (docs/units.md): the unit of force is ``B / L^2``, of moment ``B / L``,
of curvature ``1 / L``. A `Units` fixes ``L`` (``length_nm``) and ``B / L^2``
(``force_pN``) and converts both ways; ``kT`` turns the bending stiffness into a
persistence length ``B / kT``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import check_positive

__all__ = ["DNA_RISE_NM", "KT_PN_NM", "Units"]

#: kT at room temperature (about 298 K) in pN nm, the value of the units page.
KT_PN_NM = 4.11
#: The canonical rise of B-DNA per base-pair step, 0.34 nm.
DNA_RISE_NM = 0.34


@dataclass(frozen=True)
class Units:
    """Scaled units against physical ones: ``length_nm`` nanometres per scaled length and
    ``force_pN`` piconewtons per scaled force.

    Parameters
    ----------
    length_nm : float
        The unit of length ``L`` in nm (positive, finite).
    force_pN : float
        The unit of force ``B / L^2`` in pN (positive, finite).
    kT_pN_nm : float
        The thermal energy in pN nm, for persistence lengths (default 4.11, about 298 K).
    rise_nm : float
        Length of one base-pair step in nm, for lengths in bp (default 0.34).

    Raises
    ------
    ValueError
        If any of them is not positive and finite (the message names it).

    Notes
    -----
    ``s_phys = L s``, ``F_phys = (B / L^2) F``, ``M_phys = (B / L) M``,
    ``kappa_phys = kappa / L``, ``B = force_pN * length_nm^2`` (pN nm^2) and the bending
    persistence length ``B / kT``.

    Examples
    --------
    >>> u = Units.dna(persistence_nm=50.0, force_pN=20.0)
    >>> round(u.length_nm, 3), round(u.force_pN)
    (0.376, 1451)
    """

    length_nm: float
    force_pN: float
    kT_pN_nm: float = KT_PN_NM
    rise_nm: float = DNA_RISE_NM

    def __post_init__(self) -> None:
        for name in ("length_nm", "force_pN", "kT_pN_nm", "rise_nm"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))

    @classmethod
    def dna(cls, persistence_nm: float = 50.0, force_pN: float = 20.0,
            kT_pN_nm: float = KT_PN_NM, *, scaled_force: float | None = None,
            rise_nm: float = DNA_RISE_NM) -> Units:
        """The units in which a rod of bending persistence length ``persistence_nm`` pulled
        by ``force_pN`` has the scaled force ``scaled_force`` (default: the package's
        inferred force, `RodParameters` ``().force``, which is how the paper's "20 pN"
        reads).

        ``B = kT A``; the unit of force is ``force_pN / scaled_force`` and the unit of
        length ``sqrt(B / unit of force)``.
        """
        a = check_positive("persistence_nm", persistence_nm)
        f = check_positive("force_pN", force_pN)
        kt = check_positive("kT_pN_nm", kT_pN_nm)
        if scaled_force is None:
            from .params import RodParameters

            scaled_force = RodParameters().force
        fs = check_positive("scaled_force", scaled_force)
        f_unit = f / fs
        return cls(length_nm=math.sqrt(kt * a / f_unit), force_pN=f_unit, kT_pN_nm=kt,
                   rise_nm=rise_nm)

    @property
    def bending_pN_nm2(self) -> float:
        """The reference bending stiffness ``B = force_pN * length_nm^2`` in pN nm^2."""
        return self.force_pN * self.length_nm**2

    @property
    def persistence_nm(self) -> float:
        """The reference rod's bending persistence length ``B / kT`` in nm."""
        return self.bending_pN_nm2 / self.kT_pN_nm

    @property
    def moment_pN_nm(self) -> float:
        """The unit of moment ``B / L`` in pN nm."""
        return self.force_pN * self.length_nm

    @property
    def bp(self) -> float:
        """One base-pair step in scaled length units, ``rise_nm / length_nm``."""
        return self.rise_nm / self.length_nm

    # scaled -> physical and back; arrays in, float arrays out
    def length(self, scaled: Any) -> Any:
        """Scaled lengths (arc length, positions, radii) to nm."""
        return _times(scaled, self.length_nm)

    def length_scaled(self, nm: Any) -> Any:
        """Lengths in nm to scaled units."""
        return _times(nm, 1.0 / self.length_nm)

    def length_bp(self, scaled: Any) -> Any:
        """Scaled lengths to base-pair steps."""
        return _times(scaled, self.length_nm / self.rise_nm)

    def bp_scaled(self, n_bp: Any) -> Any:
        """A number of base-pair steps to a scaled length."""
        return _times(n_bp, self.rise_nm / self.length_nm)

    def force(self, scaled: Any) -> Any:
        """Scaled forces to pN."""
        return _times(scaled, self.force_pN)

    def force_scaled(self, pn: Any) -> Any:
        """Forces in pN to scaled units."""
        return _times(pn, 1.0 / self.force_pN)

    def moment(self, scaled: Any) -> Any:
        """Scaled moments (``P_psi``, ``P_phi``, ``P_theta``) to pN nm."""
        return _times(scaled, self.moment_pN_nm)

    def moment_scaled(self, pn_nm: Any) -> Any:
        """Moments in pN nm to scaled units."""
        return _times(pn_nm, 1.0 / self.moment_pN_nm)

    def curvature(self, scaled: Any) -> Any:
        """Scaled curvatures, torsions and frequencies (``omega``) to 1/nm."""
        return _times(scaled, 1.0 / self.length_nm)

    def curvature_scaled(self, per_nm: Any) -> Any:
        """Curvatures (or angular frequencies along the rod) in 1/nm to scaled units."""
        return _times(per_nm, self.length_nm)

    def orbit(self, orbit: Any) -> dict[str, np.ndarray]:
        """An orbit's rod in physical units: ``s_nm``, ``xyz_nm`` (n, 3), ``theta`` (rad),
        ``curvature_per_nm`` and ``torsion_per_nm`` (the `Orbit` ``.curvature`` and
        ``.torsion`` converted)."""
        out = {"s_nm": self.length(orbit.s), "xyz_nm": self.length(orbit.xyz),
               "theta": np.asarray(orbit.theta, dtype=float)}
        for name in ("curvature", "torsion"):
            out[f"{name}_per_nm"] = self.curvature(getattr(orbit, name))
        return out

    def to_dict(self) -> dict[str, float]:
        """The units as plain numbers (what saved files record)."""
        return {"length_nm": self.length_nm, "force_pN": self.force_pN,
                "kT_pN_nm": self.kT_pN_nm, "rise_nm": self.rise_nm}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Units:
        """The inverse of `to_dict`."""
        return cls(**{k: data[k] for k in ("length_nm", "force_pN", "kT_pN_nm", "rise_nm")
                      if k in data})

    def describe(self) -> str:
        """One line: the units and the persistence length they imply."""
        return (f"1 length unit = {self.length_nm:.6g} nm, 1 force unit = {self.force_pN:.6g}"
                f" pN (B = {self.bending_pN_nm2:.6g} pN nm^2, persistence length"
                f" {self.persistence_nm:.4g} nm at kT = {self.kT_pN_nm:g} pN nm)")


def _times(x: Any, factor: float) -> Any:
    if isinstance(x, (int, float, np.floating, np.integer)) and not isinstance(x, bool):
        return float(x) * factor
    return np.asarray(x, dtype=float) * factor
