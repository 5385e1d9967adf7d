"""Stiffness profiles E(s): the scaled Young's modulus along the arc length.

Each profile gives E and dE/ds twice: as heyoka expressions of runtime parameters (so one
compiled integrator serves every amplitude and frequency) and as numpy functions.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .._checks import BadTypeError, check_finite, check_real_array, short_repr

__all__ = ["CosineModulus", "FourierModulus", "Modulus"]


def _positive_omega(omega: Any) -> float:
    w = check_finite("omega", omega)
    if w <= 0:
        raise ValueError(f"omega must be positive, but it is {omega!r} instead")
    return w


#: Most harmonics a FourierModulus may have (its right-hand side is compiled term by term).
MAX_HARMONICS = 10_000


def _coefficients(name: str, values: Any) -> tuple[float, ...]:
    """A sequence of finite reals (bytes and strings are not: b"x" was read as [120])."""
    if isinstance(values, (str, bytes, bytearray)) or not isinstance(
            values, (Sequence, np.ndarray)):
        raise BadTypeError(f"{name} must be a sequence of real numbers, but it is"
                           f" {short_repr(values, 60)} instead")
    if len(values) > MAX_HARMONICS:
        raise ValueError(f"{name} may have at most {MAX_HARMONICS} harmonics, but it has"
                         f" {len(values)}")
    return tuple(check_finite(f"{name}[{i}]", c) for i, c in enumerate(values))


@dataclass(frozen=True)
class CosineModulus:
    """The paper's profile ``E(s) = 1 + alpha cos(omega s)`` (eq. 6).

    Parameters
    ----------
    alpha : float
        Amplitude, ``0 <= alpha < 1`` so that ``E > 0``. The paper uses 0.1 and quotes 0.66
        as the largest amplitude relevant to DNA.
    omega : float
        Angular frequency along the arc length, positive and finite; the period is
        ``2 pi / omega``.

    Raises
    ------
    ValueError
        If ``alpha`` is outside ``[0, 1)`` or ``omega`` is not positive and finite.

    Examples
    --------
    >>> m = CosineModulus(alpha=0.1, omega=0.12)
    >>> float(m(0.0))
    1.1
    """

    alpha: float
    omega: float
    kind: ClassVar[str] = "cosine"
    """The profile's kind, "cosine" (names it in provenance and in run files)."""

    def __post_init__(self) -> None:
        a = check_finite("alpha", self.alpha)
        if not 0 <= a < 1:
            raise ValueError(f"alpha must satisfy 0 <= alpha < 1, but it is {self.alpha!r} instead")
        object.__setattr__(self, "alpha", a)
        object.__setattr__(self, "omega", _positive_omega(self.omega))

    @property
    def structure(self) -> tuple[Any, ...]:
        """What fixes the compiled system (numbers are runtime parameters)."""
        return ("cosine",)

    @property
    def values(self) -> tuple[float, ...]:
        """The runtime parameters, in the order `expressions` reads them."""
        return (self.omega, self.alpha)

    @property
    def period(self) -> float:
        """The period ``2 pi / omega`` of E(s) (the strobe period)."""
        return 2 * math.pi / self.omega

    @property
    def is_even(self) -> bool:
        """E(-s) = E(s): the strobe map is reversible under P_theta -> -P_theta."""
        return True

    @property
    def min_modulus(self) -> float:
        """The smallest value of E(s), ``1 - alpha``."""
        return 1.0 - self.alpha

    def expressions(self, pars: Sequence[Any], s: Any) -> tuple[Any, Any]:
        """``(E, dE/ds)`` as heyoka expressions of ``pars = (omega, alpha)`` and ``s``."""
        import heyoka as hy

        omega, alpha = pars
        return 1.0 + alpha * hy.cos(omega * s), -alpha * omega * hy.sin(omega * s)

    def __call__(self, s: Any) -> np.ndarray:
        return 1.0 + self.alpha * np.cos(self.omega * check_real_array("s", s))

    def derivative(self, s: Any) -> np.ndarray:
        """``dE/ds`` at the arc lengths ``s`` (array_like), as a float array of their shape."""
        return -self.alpha * self.omega * np.sin(self.omega * check_real_array("s", s))

    def describe(self) -> str:
        """The profile as one line of text, e.g. ``E(s) = 1 + 0.1 cos(0.12 s)``."""
        return f"E(s) = 1 + {self.alpha:g} cos({self.omega:.10g} s)"


@dataclass(frozen=True)
class FourierModulus:
    """A general periodic profile, e.g. the stiffness of one tandem repeat:

    ``E(s) = 1 + sum_n (cos_coeffs[n-1] cos(n omega s) + sin_coeffs[n-1] sin(n omega s))``.

    Parameters
    ----------
    omega : float
        Fundamental angular frequency (positive, finite).
    cos_coeffs, sin_coeffs : sequence of float
        Coefficients of harmonics 1, 2, ...; the shorter one is padded with zeros. At least
        one harmonic.

    Raises
    ------
    ValueError
        If a coefficient is not finite, there are no harmonics, or E reaches zero or below
        somewhere on the period (checked on a fine grid refined by Newton's method).

    Examples
    --------
    >>> m = FourierModulus(omega=0.2, cos_coeffs=(0.1, 0.05))
    >>> m.is_even, m.n_harmonics
    (True, 2)
    """

    omega: float
    cos_coeffs: tuple[float, ...] = ()
    sin_coeffs: tuple[float, ...] = ()
    kind: ClassVar[str] = "fourier"
    """The profile's kind, "fourier" (names it in provenance and in run files)."""
    _min: float = field(init=False, repr=False, compare=False, default=math.nan)

    def __post_init__(self) -> None:
        object.__setattr__(self, "omega", _positive_omega(self.omega))
        cs = _coefficients("cos_coeffs", self.cos_coeffs)
        ds = _coefficients("sin_coeffs", self.sin_coeffs)
        n = max(len(cs), len(ds))
        if n == 0:
            raise ValueError("FourierModulus needs at least one harmonic, but both coefficient"
                             " lists are empty")
        cs += (0.0,) * (n - len(cs))
        ds += (0.0,) * (n - len(ds))
        object.__setattr__(self, "cos_coeffs", cs)
        object.__setattr__(self, "sin_coeffs", ds)
        emin = self._minimum()
        if not emin > 0:
            raise ValueError(f"the coefficients let E(s) reach {emin:.6g} <= 0; the modulus must"
                             " stay positive")
        object.__setattr__(self, "_min", emin)

    def _minimum(self) -> float:
        """min E over a period: E on a grid of 64 points per shortest wavelength by one
        real FFT, then Newton's method on dE/dx = 0 from the lowest local minima.

        # NOTE: the grid used to be evaluated as an (n, 64 n) matrix of sines and cosines,
        # O(n^2) time and memory (400 harmonics: 11 s and 247 MB; 3000: > 10 GB). The FFT
        # costs O(n log n), and only the 16 lowest grid minima are refined, each by O(n)
        # sums; the global minimum lies within a grid step of one of them.
        """
        n = self.n_harmonics
        m = 64 * n
        c = np.asarray(self.cos_coeffs)
        d = np.asarray(self.sin_coeffs)
        spec = np.zeros(m // 2 + 1, dtype=complex)
        spec[0] = m
        spec[1 : n + 1] = (c - 1j * d) * (m / 2)
        e = np.fft.irfft(spec, m)  # E(2 pi j / m), j = 0 .. m-1
        local = np.flatnonzero((e <= np.roll(e, 1)) & (e <= np.roll(e, -1)))
        x = 2 * np.pi * local[np.argsort(e[local])[:16]] / m
        k = np.arange(1, n + 1)[:, None]
        cc, dd = c[:, None], d[:, None]
        for _ in range(8):  # Newton on dE/dx = 0 from the candidates
            d1 = (k * (-cc * np.sin(k * x) + dd * np.cos(k * x))).sum(0)
            d2 = (k**2 * (-cc * np.cos(k * x) - dd * np.sin(k * x))).sum(0)
            step = np.where(d2 > 0, d1 / np.where(d2 > 0, d2, 1.0), 0.0)
            x = x - np.clip(step, -0.5 / n, 0.5 / n)
        refined = (1 + (cc * np.cos(k * x) + dd * np.sin(k * x)).sum(0)).min()
        return float(min(refined, e.min()))

    @property
    def n_harmonics(self) -> int:
        """The number n of harmonics (the length of ``cos_coeffs`` and ``sin_coeffs``)."""
        return len(self.cos_coeffs)

    @property
    def structure(self) -> tuple[Any, ...]:
        """What fixes the compiled system: the kind and ``n_harmonics``."""
        return ("fourier", self.n_harmonics)

    @property
    def values(self) -> tuple[float, ...]:
        """The runtime parameters: ``omega``, the cosine, then the sine coefficients."""
        return (self.omega, *self.cos_coeffs, *self.sin_coeffs)

    @property
    def period(self) -> float:
        """The period ``2 pi / omega`` of E(s) (the strobe period)."""
        return 2 * math.pi / self.omega

    @property
    def is_even(self) -> bool:
        """E(-s) = E(s) (no sine terms): the strobe map is reversible."""
        return all(d == 0 for d in self.sin_coeffs)

    @property
    def min_modulus(self) -> float:
        """The smallest value of E(s) over a period (Newton from a fine grid)."""
        return self._min

    def expressions(self, pars: Sequence[Any], s: Any) -> tuple[Any, Any]:
        """``(E, dE/ds)`` as heyoka expressions of ``pars`` (laid out as `values`) and ``s``."""
        import heyoka as hy

        n = self.n_harmonics
        omega, cs, ds = pars[0], pars[1 : n + 1], pars[n + 1 : 2 * n + 1]
        e, de = 1.0, 0.0
        for k in range(1, n + 1):
            arg = k * omega * s
            cos_k, sin_k = hy.cos(arg), hy.sin(arg)
            e = e + cs[k - 1] * cos_k + ds[k - 1] * sin_k
            de = de + k * omega * (ds[k - 1] * cos_k - cs[k - 1] * sin_k)
        return e, de

    def _harmonics(self, s: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        s = check_real_array("s", s)
        k = np.arange(1, self.n_harmonics + 1).reshape((-1,) + (1,) * s.ndim)
        arg = k * self.omega * s
        c = np.asarray(self.cos_coeffs).reshape(k.shape)
        d = np.asarray(self.sin_coeffs).reshape(k.shape)
        return np.cos(arg), np.sin(arg), c * k, d * k

    def __call__(self, s: Any) -> np.ndarray:
        cos_k, sin_k, ck, dk = self._harmonics(s)
        k = np.arange(1, self.n_harmonics + 1).reshape(ck.shape)
        return 1.0 + ((ck * cos_k + dk * sin_k) / k).sum(0)

    def derivative(self, s: Any) -> np.ndarray:
        """``dE/ds`` at the arc lengths ``s`` (array_like), as a float array of their shape."""
        cos_k, sin_k, ck, dk = self._harmonics(s)
        return self.omega * (dk * cos_k - ck * sin_k).sum(0)

    def describe(self) -> str:
        """The profile as one line of text, ``E(s) = 1 +c1 cos(1 w s) ..., w = omega``."""
        terms = [f"{c:+g} cos({k} w s)" for k, c in enumerate(self.cos_coeffs, 1) if c]
        terms += [f"{d:+g} sin({k} w s)" for k, d in enumerate(self.sin_coeffs, 1) if d]
        return f"E(s) = 1 {' '.join(terms)}, w = {self.omega:.10g}"


Modulus = CosineModulus | FourierModulus
