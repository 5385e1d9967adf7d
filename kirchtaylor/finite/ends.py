"""End conditions of a finite rod: frozen, validated at construction.

Conventions: the rod starts at the origin with its director frame the identity
(``d1 = e1``, ``d2 = e2``, ``d3 = e3``: the tangent along ``e3``); every end condition is
written in that frame. A frame is a 3 x 3 matrix whose rows are ``d1, d2, d3``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import MAX_POINTS, BadTypeError, check_count, check_finite, check_real_array

__all__ = ["Clamped", "Ends", "Ring", "Tweezers", "rotation_about_z"]

_ORTHO_TOL = 1e-12


def rotation_about_z(angle: float) -> np.ndarray:
    """The frame (rows d1, d2, d3) of the start's frame turned by ``angle`` about e3."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def _vector(name: str, value: Any) -> np.ndarray:
    arr = check_real_array(name, value)  # TypeError for strings, booleans, complex, objects
    if arr.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), but its shape is {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite, but it is {arr.tolist()!r}")
    return arr


def _frame(name: str, value: Any) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise BadTypeError(f"{name} must be a 3 x 3 array (rows d1, d2, d3), but it is"
                           f" {value!r}") from None
    if arr.shape != (3, 3):
        raise ValueError(f"{name} must have shape (3, 3) (rows d1, d2, d3), but its shape is"
                         f" {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite")
    err = float(np.abs(arr @ arr.T - np.eye(3)).max())
    if err > _ORTHO_TOL or np.linalg.det(arr) < 0:
        raise ValueError(f"{name} must be a right-handed orthonormal frame (rows d1, d2, d3),"
                         f" but |F F^T - I| = {err:.3g} and det = {np.linalg.det(arr):.6g}")
    return arr


@dataclass(frozen=True)
class Clamped:
    """Both ends clamped: the end's centreline point and director frame are given.

    Parameters
    ----------
    position : array_like, shape (3,)
        ``r(L)`` in the start's frame (the start is at the origin, its tangent along e3).
        Its distance from the origin must not exceed the rod's length (checked by `bvp`).
    frame : array_like, shape (3, 3), optional
        Rows ``d1, d2, d3`` of the end's frame in the start's frame; default the identity
        (the end parallel to the start).

    Raises
    ------
    ValueError
        For a position or frame of the wrong shape or not finite, or a frame that is not
        right-handed orthonormal (to 1e-12).

    Examples
    --------
    >>> Clamped(position=(0.0, 0.0, 0.9)).frame.tolist()[2]
    [0.0, 0.0, 1.0]
    """

    position: Any
    frame: Any = field(default_factory=lambda: np.eye(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vector("position", self.position))
        object.__setattr__(self, "frame", _frame("frame", self.frame))

    @property
    def axisymmetric(self) -> bool:
        """The end lies on the start's tangent line with its tangent along e3: rotating a
        solution about e3 (with the opposite material rotation) gives another solution."""
        p, f = self.position, self.frame
        scale = max(1.0, float(np.abs(p).max()))
        return bool(abs(p[0]) <= 1e-14 * scale and abs(p[1]) <= 1e-14 * scale
                    and abs(f[2, 2] - 1.0) <= 1e-15)


@dataclass(frozen=True)
class Tweezers:
    """Magnetic tweezers: the start clamped, a given force along e3 on the end, the end's
    frame turned ``turns`` times about e3, its position free.

    Parameters
    ----------
    force : float
        The tension pulling the end along +e3 (scaled units; negative: a compression).
    turns : float
        The end's rotation about e3 in turns (the magnet's). The end frame only fixes
        ``turns`` modulo 1: which solution (which linking number) a solve finds is set by
        its guess, and a continuation in ``turns`` follows it continuously.

    Attributes
    ----------
    axisymmetric : bool
        True: a solution turned about e3 (with the opposite material rotation) is one
        again.

    Raises
    ------
    TypeError, ValueError
        For a force or turns that are not finite real numbers.

    Examples
    --------
    >>> Tweezers(force=2.0, turns=0.25).frame.round(12).tolist()[0]
    [0.0, 1.0, 0.0]
    """

    force: float
    turns: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "force", check_finite("force", self.force))
        object.__setattr__(self, "turns", check_finite("turns", self.turns))

    @property
    def frame(self) -> np.ndarray:
        """The end's frame: the start's turned by ``2 pi turns`` about e3."""
        return rotation_about_z(2 * math.pi * self.turns)

    axisymmetric = True


@dataclass(frozen=True)
class Ring:
    """A closed rod: the end meets the start with the same frame, the material frame
    turning ``link`` times about the centreline on the way (its linking number with a
    line drawn on the rod's surface).

    Parameters
    ----------
    link : int
        The linking number, an integer (the frame must close).

    Attributes
    ----------
    axisymmetric : bool
        False (a ring's symmetry, the turn about its start's tangent, is handled by the
        stability test, which knows that field vanishes at both ends).

    Raises
    ------
    TypeError
        For a non-integer ``link``.
    """

    link: int = 0

    def __post_init__(self) -> None:
        v = self.link
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            if isinstance(v, (float, np.floating)) and float(v).is_integer():
                object.__setattr__(self, "link", int(v))
                return
            raise BadTypeError(f"link must be an integer (a closed frame has a whole"
                               f" linking number), but it is {v!r} instead")
        # a linking number of either sign; its size bounds the twist the shooting resolves
        object.__setattr__(self, "link", check_count("link", v, -MAX_POINTS, MAX_POINTS))

    @property
    def position(self) -> np.ndarray:
        """The end's position: the start's, the origin."""
        return np.zeros(3)

    @property
    def frame(self) -> np.ndarray:
        """The end's frame: the start's, the identity."""
        return np.eye(3)

    axisymmetric = False


Ends = Clamped | Tweezers | Ring
