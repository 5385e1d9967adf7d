"""Stiffness profiles E(s): the scaled Young's modulus along the arc length.

Each profile gives E and dE/ds twice: as heyoka expressions of runtime parameters (so one
compiled integrator serves every amplitude and frequency) and as numpy functions.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from .._checks import BadTypeError, check_finite, check_real_array, short_repr

__all__ = ["CosineModulus", "FourierModulus", "Modulus", "SampleFit"]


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

    ``E(s) = 1 + amplitude sum_n (cos_coeffs[n-1] cos(n omega s) + sin_coeffs[n-1]
    sin(n omega s))``.

    Parameters
    ----------
    omega : float
        Fundamental angular frequency (positive, finite).
    cos_coeffs, sin_coeffs : sequence of float
        Coefficients of harmonics 1, 2, ...; the shorter one is padded with zeros. At least
        one harmonic.
    amplitude : float
        An overall factor of the variation (default 1; 0 is the homogeneous rod's E). A
        runtime parameter like the coefficients: continuation in ``"amplitude"`` moves it.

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
    amplitude: float = 1.0
    kind: ClassVar[str] = "fourier"
    """The profile's kind, "fourier" (names it in provenance and in run files)."""
    _min: float = field(init=False, repr=False, compare=False, default=math.nan)
    _fit: SampleFit | None = field(init=False, repr=False, compare=False, default=None)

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
        amp = check_finite("amplitude", self.amplitude)
        if amp < 0:
            raise ValueError(f"amplitude must be >= 0, but it is {self.amplitude!r} instead")
        object.__setattr__(self, "amplitude", amp)
        emin = 1.0 + amp * (self._minimum() - 1.0)  # min of 1 + a X is 1 + a min X, a >= 0
        if not emin > 0:
            raise ValueError(f"the coefficients (times amplitude = {amp:g}) let E(s) reach"
                             f" {emin:.6g} <= 0; the modulus must stay positive")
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

    @classmethod
    def from_samples(cls, values: Any, omega: float, n_harmonics: int | None = None
                     ) -> FourierModulus:
        """The Fourier series of one period of a sampled profile, relative to its mean.

        Parameters
        ----------
        values : array_like, shape (m,)
            ``m >= 2`` positive samples of the stiffness at ``s_j = j T / m``,
            ``j = 0 .. m-1``, ``T = 2 pi / omega`` (one value per base-pair step, say); any
            unit: they are divided by their mean, so that ``E(s) = B(s) / <B>``.
        omega : float
            The fundamental angular frequency (positive, finite): the period is one
            period of the samples.
        n_harmonics : int, optional
            Harmonics kept, ``1 <= n_harmonics <= m // 2``; default ``m // 2``, all that
            ``m`` samples resolve (the series then passes through every sample).

        Returns
        -------
        FourierModulus
            Its ``fit`` (a `SampleFit`) reports the samples, their mean and the truncation
            error at the samples.

        Raises
        ------
        ValueError
            If ``values`` is not a 1-D array of at least two finite positive numbers,
            ``n_harmonics`` is out of range, or the truncated series reaches ``E <= 0``.

        Notes
        -----
        With ``X_k = sum_j e_j exp(-2 pi i j k / m)`` the discrete Fourier transform of
        ``e_j = values_j / mean(values)``: ``cos_coeffs[k-1] = 2 Re X_k / m`` and
        ``sin_coeffs[k-1] = -2 Im X_k / m`` for ``k < m / 2``; the Nyquist harmonic
        ``k = m / 2`` of an even ``m`` has ``Re X_k / m`` (and no sine, which vanishes on the
        samples). Kept whole, the series interpolates the samples exactly.

        Examples
        --------
        >>> m = FourierModulus.from_samples([1.2, 0.8], omega=3.0)
        >>> [round(c, 12) for c in m.cos_coeffs], round(m.fit.max_error, 12)
        ([0.2], 0.0)
        """
        from .._checks import BadTypeError, check_count

        try:
            raw = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise BadTypeError("values must be an array of numbers, but it is"
                               f" {values!r} instead") from None
        if raw.ndim != 1 or raw.size < 2:
            raise ValueError("values must be one period of samples, a 1-D array of at least"
                             f" 2 numbers, but it has shape {raw.shape}")
        if not np.all(np.isfinite(raw)):
            j = int(np.argmin(np.isfinite(raw)))
            raise ValueError(f"values must be finite, but values[{j}] is {raw[j]!r}")
        if not np.all(raw > 0):
            j = int(np.argmin(raw > 0))
            raise ValueError(f"values must be positive (a stiffness), but values[{j}] ="
                             f" {raw[j]!r}")
        w = _positive_omega(omega)
        m = raw.size
        n_max = m // 2
        n = n_max if n_harmonics is None else check_count("n_harmonics", n_harmonics, 1, n_max)
        mean = float(raw.mean())
        e = raw / mean
        x = np.fft.rfft(e)
        k = np.arange(1, n + 1)
        c = 2 * x.real[k] / m
        d = -2 * x.imag[k] / m
        if m % 2 == 0 and n == n_max:  # the Nyquist term is counted once
            c[-1] /= 2
            d[-1] = 0.0
        try:
            mod = cls(omega=w, cos_coeffs=tuple(c.tolist()), sin_coeffs=tuple(d.tolist()))
        except ValueError as exc:
            raise ValueError(f"with n_harmonics = {n} of {n_max} the truncated series is not a"
                             f" valid modulus: {exc}; keep more harmonics") from None
        fitted = mod(np.arange(m) * (mod.period / m))
        err = fitted - e
        power = float(np.sum(np.abs(x[1 : n_max + 1]) ** 2))
        kept = float(np.sum(np.abs(x[1 : n + 1]) ** 2))
        fit = SampleFit(samples=tuple(raw.tolist()), mean=mean, n_harmonics=n,
                        max_error=float(np.max(np.abs(err))),
                        rms_error=float(np.sqrt(np.mean(err**2))),
                        variance_kept=1.0 if power == 0 else kept / power)
        object.__setattr__(mod, "_fit", fit)
        return mod

    @property
    def fit(self) -> SampleFit | None:
        """How `from_samples` built this profile (None for one given by its coefficients)."""
        return self._fit

    def scaled(self, amplitude: float) -> FourierModulus:
        """The profile ``1 + amplitude (E - 1)`` (0 is the homogeneous rod, 1 this profile):
        the same coefficients, ``amplitude`` times this one's."""
        a = check_finite("amplitude", amplitude)
        if a < 0:
            raise ValueError(f"amplitude must be >= 0, but it is {amplitude!r} instead")
        return replace(self, amplitude=a * self.amplitude)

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
        """The runtime parameters: ``omega``, the cosine, then the sine coefficients, then
        ``amplitude``."""
        return (self.omega, *self.cos_coeffs, *self.sin_coeffs, self.amplitude)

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

    def expressions(self, pars: Sequence[Any], s: Any, *, method: str = "chebyshev"
                    ) -> tuple[Any, Any]:
        """``(E, dE/ds)`` as heyoka expressions of ``pars`` (laid out as `values`) and ``s``.

        ``method="chebyshev"`` (the default) builds ``cos(k x)`` and ``sin(k x)``,
        ``x = omega s``, from ``cos x`` and ``sin x`` alone by the Chebyshev recurrences
        ``C_k = 2 cos(x) C_{k-1} - C_{k-2}`` and ``S_k = 2 cos(x) S_{k-1} - S_{k-2}``;
        ``method="direct"`` takes one ``cos``/``sin`` pair per harmonic (the representation
        before 0.3, kept to test against).

        # NOTE: one sin/cos pair instead of n (benchmarks/many_harmonics.py as of 92b1214, which
        # compared the representations): in full mode a Taylor step is 1.2x (12 harmonics) to 1.5x
        # (40) faster and the compilation shorter (40: 5.3 against 8.2 CPU s); in compact mode
        # (above COMPACT_HARMONICS) the step is 1.1x faster and compiles in 1.5-1.8 CPU s at 100
        # harmonics. The recurrence's rounding at 100 harmonics is 1.6e-15 against 30-digit sums
        # (numpy's direct cos/sin: 1.3e-15). The strobe-map, periodic-orbit, tangent and shape
        # systems no longer use these expressions: they carry the harmonics as linear oscillators
        # (`kirchtaylor.model.equations.system`); the parameter-variational systems (and the finite
        # rods) still do.
        """
        import heyoka as hy

        n = self.n_harmonics
        omega, cs, ds = pars[0], pars[1 : n + 1], pars[n + 1 : 2 * n + 1]
        amp = pars[2 * n + 1]
        if method == "direct":
            e, de = 0.0, 0.0
            for k in range(1, n + 1):
                arg = k * omega * s
                cos_k, sin_k = hy.cos(arg), hy.sin(arg)
                e = e + cs[k - 1] * cos_k + ds[k - 1] * sin_k
                de = de + k * omega * (ds[k - 1] * cos_k - cs[k - 1] * sin_k)
            return 1.0 + amp * e, amp * de
        if method != "chebyshev":
            raise ValueError(f"method must be 'chebyshev' or 'direct', but it is {method!r}")
        c1, s1 = hy.cos(omega * s), hy.sin(omega * s)
        two_c = 2.0 * c1
        cheb_c: list[Any] = [hy.expression(1.0), c1]
        cheb_s: list[Any] = [hy.expression(0.0), s1]
        for _ in range(2, n + 1):
            cheb_c.append(two_c * cheb_c[-1] - cheb_c[-2])
            cheb_s.append(two_c * cheb_s[-1] - cheb_s[-2])
        e = hy.sum([cs[k - 1] * cheb_c[k] + ds[k - 1] * cheb_s[k] for k in range(1, n + 1)])
        de = hy.sum([float(k) * (ds[k - 1] * cheb_c[k] - cs[k - 1] * cheb_s[k])
                     for k in range(1, n + 1)])
        return 1.0 + amp * e, (amp * omega) * de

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
        return 1.0 + self.amplitude * ((ck * cos_k + dk * sin_k) / k).sum(0)

    def derivative(self, s: Any) -> np.ndarray:
        """``dE/ds`` at the arc lengths ``s`` (array_like), as a float array of their shape."""
        cos_k, sin_k, ck, dk = self._harmonics(s)
        return self.amplitude * self.omega * (dk * cos_k - ck * sin_k).sum(0)

    def describe(self) -> str:
        """The profile as one line of text, ``E(s) = 1 +c1 cos(1 w s) ..., w = omega``."""
        terms = [f"{c:+g} cos({k} w s)" for k, c in enumerate(self.cos_coeffs, 1) if c]
        terms += [f"{d:+g} sin({k} w s)" for k, d in enumerate(self.sin_coeffs, 1) if d]
        if len(terms) > 8:
            terms = terms[:6] + [f"... ({len(terms)} terms)"]
        series = " ".join(terms)
        if self.amplitude != 1.0:
            series = f"{self.amplitude:g} ({series})"
        return f"E(s) = 1 {series}, w = {self.omega:.10g}"


@dataclass(frozen=True)
class SampleFit:
    """How `FourierModulus.from_samples` fitted a profile to its samples.

    Attributes
    ----------
    samples : tuple of float
        The samples as given (before dividing by their mean).
    mean : float
        Their mean, the unit of E.
    n_harmonics : int
        Harmonics kept.
    max_error, rms_error : float
        Largest and root-mean-square difference between the truncated series and the
        normalised samples, at the samples (0 to round-off when every harmonic is kept).
    variance_kept : float
        Fraction of the samples' variance that the kept harmonics carry (Parseval).
    """

    samples: tuple[float, ...]
    mean: float
    n_harmonics: int
    max_error: float
    rms_error: float
    variance_kept: float


Modulus = CosineModulus | FourierModulus
